"""``--settings FILE`` and the recognition flags: parsed, merged over the file, checked, and
handed to recognize, segment, --follow and batch."""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import Any

import pytest

from taskrec.apps.cli import build_parser, main
from taskrec.apps.commands import follow, segment
from taskrec.apps.commands.settings_options import SETTING_FLAGS, settings_from_args
from taskrec.control.controller import SolverSettings
from taskrec.recognition.settings import RecognitionSettings, SettingsError
from taskrec.sequence.settings import SegmentationSettings


def parse(*argv: str) -> argparse.Namespace:
    return build_parser().parse_args(["recognize", "m.npz", *argv])


def test_no_option_means_the_default_settings_untouched() -> None:
    assert settings_from_args(parse()) is None


def test_flags_set_their_fields() -> None:
    settings = settings_from_args(
        parse("--floor", "0.01", "--significance", "4", "--decision-step", "0", "--damping", "0")
    )
    assert settings == RecognitionSettings(
        floor=0.01, significance=4.0, decision_step=0.0, controller=SolverSettings(damping=0.0)
    )


def test_flags_override_the_file_and_the_file_keeps_the_rest(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text("floor: 0.005\nmoving_snr: 7\ncontroller:\n  damping: 0.2\n")
    from_file = settings_from_args(parse("--settings", str(path)))
    assert from_file == RecognitionSettings(
        floor=0.005, moving_snr=7.0, controller=SolverSettings(damping=0.2)
    )
    both = settings_from_args(parse("--settings", str(path), "--floor", "0.02", "--damping", "0"))
    assert both == RecognitionSettings(
        floor=0.02, moving_snr=7.0, controller=SolverSettings(damping=0.0)
    )


def test_out_of_range_flag_is_named() -> None:
    with pytest.raises(SettingsError, match=r"^--floor: field 'floor'"):
        settings_from_args(parse("--floor", "1.5"))
    with pytest.raises(SettingsError, match=r"^--damping: field 'controller.damping'"):
        settings_from_args(parse("--damping", "-1"))


def test_a_non_number_flag_is_an_argparse_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        parse("--significance", "high")
    assert exit_info.value.code == 2
    assert "not a number: 'high'" in capsys.readouterr().err


def test_help_quotes_the_true_defaults() -> None:
    defaults = RecognitionSettings()
    for _, _, field, help_text in SETTING_FLAGS:
        obj: Any = defaults
        for part in field.split("."):
            obj = getattr(obj, part) if obj is not None else None
        if obj is None:  # a default read from the motion
            assert "(default: the sampling period)" in help_text or (
                "(default: estimated" in help_text
            ), field
            continue
        quoted = re.search(r"default ([0-9.e-]+)", help_text)
        assert quoted is not None, field
        assert float(quoted.group(1)) == obj, field


@pytest.mark.parametrize(
    "argv",
    [
        ["recognize", "m.npz"],
        ["recognize", "--follow"],
        ["segment", "m.npz"],
        ["batch", "d", "--out", "o"],
    ],
)
def test_every_recognizing_command_has_the_options(argv: list[str]) -> None:
    args = build_parser().parse_args([*argv, "--settings", "s.yaml", "--decision-step", "0.1"])
    assert args.settings == "s.yaml" and args.decision_step == 0.1


def test_bad_settings_file_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "s.yaml"
    path.write_text("flor: 0.1\n")
    assert main(["recognize", str(tmp_path / "m.npz"), "--settings", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown field 'flor'" in err[0] and str(path) in err[0]


def test_segment_and_follow_pass_the_settings_down() -> None:
    seg = segment._segmentation_settings(
        build_parser().parse_args(["segment", "m.npz", "--floor", "0.01"])
    )
    assert seg == SegmentationSettings(recognition=RecognitionSettings(floor=0.01))
    stream = follow._stream_settings(parse("--follow", "--significance", "5"))
    assert stream is not None
    assert stream.segmentation.recognition == RecognitionSettings(significance=5.0)
    assert segment._segmentation_settings(build_parser().parse_args(["segment", "m"])) is None
    assert follow._stream_settings(parse("--follow")) is None
