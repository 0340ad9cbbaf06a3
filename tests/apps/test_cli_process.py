"""The ``taskrec`` process itself: start-up imports nothing heavy, and a reader that stops
reading (``taskrec ... | head``) ends it quietly."""

from __future__ import annotations

import subprocess
import sys
import textwrap

HEAVY = (
    "numpy",
    "pinocchio",
    "scipy",
    "matplotlib",
    "yaml",
    "taskrec.recognition",
    "taskrec.sequence",
    "taskrec.control",
    "taskrec.experiments",
    "taskrec.human",
)


def python(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120
    )


def test_building_the_parser_imports_nothing_heavy() -> None:
    done = python(
        f"""
        import sys
        from taskrec.apps.cli import build_parser
        build_parser().format_help()
        for argv in (["recognize", "x"], ["segment", "x"], ["batch", "d", "--out", "o"]):
            build_parser().parse_args(argv)
        print(sorted(m for m in sys.modules if m.split(".")[0] in {HEAVY!r} or m in {HEAVY!r}
                     or any(m.startswith(h + ".") for h in {HEAVY!r})))
        """
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_help_runs_and_lists_every_command() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "taskrec", "--help"], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0
    for command in ("demo", "recognize", "segment", "batch", "report", "view", "imitate"):
        assert command in done.stdout


def test_broken_pipe_exits_quietly_with_code_0() -> None:
    # A command whose output's reader went away: BrokenPipeError is an OSError, and was
    # reported as "taskrec: error: Broken pipe" with exit code 2.
    done = python(
        """
        import sys
        from taskrec.apps.commands import simulate

        def reader_gone(args):
            raise BrokenPipeError(32, "Broken pipe")

        simulate.run_info = reader_gone
        from taskrec.apps.cli import main
        sys.exit(main(["info", "x.npz"]))
        """
    )
    assert done.returncode == 0
    assert done.stderr == ""


def test_broken_pipe_of_a_real_pipe_is_quiet() -> None:
    # The command writes more than a pipe holds into a pipe whose reader has closed.
    script = """
        import sys
        from taskrec.apps.commands import simulate

        def chatty(args):
            for _ in range(100_000):
                print("x" * 80)
            return 0

        simulate.run_info = chatty
        from taskrec.apps.cli import main
        sys.exit(main(["info", "x.npz"]))
        """
    process = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(script)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert process.stdout is not None and process.stderr is not None
    process.stdout.read(100)
    process.stdout.close()
    stderr = process.stderr.read().decode()
    assert process.wait(timeout=120) == 0, stderr
    assert "Broken pipe" not in stderr and "Traceback" not in stderr


def test_other_os_errors_still_give_one_line_and_code_2() -> None:
    done = python(
        """
        import sys
        from taskrec.apps.commands import simulate

        def missing(args):
            raise FileNotFoundError(2, "No such file or directory", "m.npz")

        simulate.run_info = missing
        from taskrec.apps.cli import main
        sys.exit(main(["info", "m.npz"]))
        """
    )
    assert done.returncode == 2
    assert done.stderr == "taskrec: error: No such file or directory: m.npz\n"
