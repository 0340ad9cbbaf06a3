"""User text files (YAML and JSON) read safely, and the field checks their schemas share.

Every YAML or JSON file taskrec reads from the user (stack, candidate, settings, result,
segmentation and capture-mapping files) goes through :func:`load_yaml`, :func:`load_json` or
:func:`load_data`, so that a broken or hostile file gets a one-line error of the caller's
:class:`~taskrec.errors.TaskrecError` subclass naming the file, never a traceback, a hang or
runaway memory:

* only regular files are read: a named pipe (FIFO), a device (``/dev/zero``, also through a
  symbolic link), a socket or a folder is refused before it is opened for reading;
* a file holds at most :data:`MAX_TEXT_BYTES` (64 MiB), a YAML file at most
  :data:`MAX_YAML_BYTES` (2 MiB: the YAML parser is pure Python and reads about 0.1 to 1 MB/s,
  and hand-written YAML files are a few kB);
* text is UTF-8 (a leading byte-order mark is skipped);
* YAML is read with a safe loader (plain data, never Python objects) that refuses anchors and
  aliases (``&a`` / ``*a``: a few hundred bytes of nested aliases expand to gigabytes) and
  duplicate mapping keys (the last one would silently win); JSON refuses duplicate keys too;
* nesting is at most :data:`MAX_DEPTH` levels deep, and integers have at most 4300 digits
  (Python's limit on converting text to an integer).

Error messages quote at most :data:`QUOTE_LIMIT` characters of a value (:func:`quoted`). The
``*_field`` helpers check one field of parsed content and raise ``error("<field>: must be ...,
not <value>")``.
"""

from __future__ import annotations

import codecs
import json
import numbers
import os
import reprlib
import stat
from pathlib import Path
from typing import Any, TypeGuard

import yaml

from taskrec.errors import TaskrecError

#: Largest text file read [bytes] (64 MiB): results and segmentations of long motions fit.
MAX_TEXT_BYTES = 64 * 2**20
#: Largest YAML file read [bytes] (2 MiB): about 20 s of parsing at worst on a slow machine.
MAX_YAML_BYTES = 2 * 2**20
#: Deepest nesting of lists and mappings accepted (taskrec's formats need fewer than 10).
MAX_DEPTH = 100
#: Most characters of a value an error message quotes.
QUOTE_LIMIT = 80
#: Python's limit on the digits of an integer read from text (``sys.get_int_max_str_digits``).
_MAX_DIGITS = 4300

ErrorType = type[TaskrecError]


class _ShortRepr(reprlib.Repr):
    """``repr`` that never renders a whole large value (lists, mappings and strings are cut
    while rendering, so the cost is bounded too)."""

    def __init__(self) -> None:
        super().__init__()
        self.maxlevel = 3
        self.maxlist = self.maxtuple = self.maxset = self.maxdict = 8
        self.maxstring = self.maxother = self.maxlong = QUOTE_LIMIT

    def repr_int(self, x: int, level: int) -> str:
        """An integer too long to print in full is described by its size."""
        if x.bit_length() > 3 * _MAX_DIGITS:
            return f"<an integer of {x.bit_length()} bits>"
        return super().repr_int(x, level)


_SHORT = _ShortRepr()


def quoted(value: Any, limit: int = QUOTE_LIMIT) -> str:
    """``repr(value)`` for an error message, cut to at most ``limit`` characters (``...`` at
    the end when cut); a huge value is never rendered in full."""
    text = _SHORT.repr(value)
    text = " ".join(text.split()) if "\n" in text else text
    return text if len(text) <= limit else text[: max(limit - 3, 1)] + "..."


def _one_line(text: str, limit: int = 2 * QUOTE_LIMIT) -> str:
    """``text`` on one line, cut to ``limit`` characters."""
    line = " ".join(str(text).split())
    return line if len(line) <= limit else line[: limit - 3] + "..."


_NOT_REGULAR = (
    (stat.S_ISFIFO, "a named pipe (FIFO)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _check_status(path: Path, status: os.stat_result, error: ErrorType, limit: int) -> None:
    """Refuse anything but a regular file of at most ``limit`` bytes."""
    mode = status.st_mode
    if stat.S_ISDIR(mode):
        raise error(f"{path}: is a folder, not a file")
    if not stat.S_ISREG(mode):
        kind = next((name for test, name in _NOT_REGULAR if test(mode)), "not a regular file")
        raise error(f"{path}: is {kind}; only regular files are read")
    if status.st_size > limit:
        raise error(
            f"{path}: {status.st_size} bytes, more than the {limit / 2**20:g} MiB such a file "
            "may have"
        )


def _status(path: Path, error: ErrorType) -> os.stat_result:
    """``os.stat(path)`` (following symbolic links), its failures as ``error``."""
    try:
        return os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        raise error(f"{path}: file not found") from None
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror or exc})") from None
    except ValueError:  # a NUL character in the path
        raise error(f"{quoted(str(path))}: not a valid file name") from None


def check_regular_file(
    path: str | Path, error: ErrorType = TaskrecError, limit: int = MAX_TEXT_BYTES
) -> None:
    """Refuse (as ``error``) a path that is missing, not a regular file (a FIFO, a device, a
    folder) or larger than ``limit`` bytes, without opening it."""
    path = Path(path)
    _check_status(path, _status(path, error), error, limit)


def read_bytes(
    path: str | Path, error: ErrorType = TaskrecError, limit: int = MAX_TEXT_BYTES
) -> bytes:
    """The content of the regular file ``path``, of at most ``limit`` bytes.

    The file is checked (``os.stat``, following symbolic links) before it is opened, so a FIFO
    or a device is refused without blocking or reading; it is opened non-blocking and checked
    again on the open descriptor, in case it was replaced in between.

    Raises:
        error: Missing, unreadable, not a regular file, or larger than ``limit``.
    """
    path = Path(path)
    _check_status(path, _status(path, error), error, limit)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror or exc})") from None
    try:
        _check_status(path, os.fstat(fd), error, limit)
        with os.fdopen(fd, "rb", closefd=False) as handle:
            data = handle.read(limit + 1)
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)
    if len(data) > limit:  # grew since it was checked
        raise error(f"{path}: more than the {limit / 2**20:g} MiB such a file may have")
    return data


def read_text(
    path: str | Path, error: ErrorType = TaskrecError, limit: int = MAX_TEXT_BYTES
) -> str:
    """The UTF-8 text of the regular file ``path`` (:func:`read_bytes`; a leading byte-order
    mark is dropped).

    Raises:
        error: As :func:`read_bytes`, or the content is not UTF-8 text.
    """
    raw = read_bytes(path, error, limit)
    if raw.startswith(codecs.BOM_UTF8):
        raw = raw[len(codecs.BOM_UTF8) :]
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            f"{path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})"
        ) from None


class _SafeLoader(yaml.SafeLoader):
    """YAML's safe loader that also refuses anchors, aliases, duplicate keys and nesting
    deeper than :data:`MAX_DEPTH`."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        """The next node; an alias, an anchor or one level too many is refused."""
        event = self.peek_event()
        anchor = getattr(event, "anchor", None)
        if anchor is not None:
            sign = "*" if isinstance(event, yaml.AliasEvent) else "&"
            raise yaml.composer.ComposerError(
                None,
                None,
                f"YAML anchors and aliases ({sign}{anchor[:30]}) are not accepted; "
                "write the value out",
                event.start_mark,
            )
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise yaml.composer.ComposerError(
                    None,
                    None,
                    f"nested too deeply (more than {MAX_DEPTH} levels)",
                    event.start_mark,
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        """A mapping; a key given twice is refused (YAML would keep the last one)."""
        if isinstance(node, yaml.MappingNode):
            seen: set[Any] = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    if key in seen:
                        raise yaml.constructor.ConstructorError(
                            None, None, f"duplicate key {quoted(key)}", key_node.start_mark
                        )
                    seen.add(key)
                except TypeError:  # unhashable: the base class says so
                    break
        return super().construct_mapping(node, deep=deep)


def _value_error(exc: ValueError, source: str, form: str) -> str:
    """The message of a ValueError met while building values (a huge integer, a date that
    does not exist)."""
    if "Exceeds the limit" in str(exc):
        return f"{source}: an integer of more than {_MAX_DIGITS} digits"
    return f"{source}: invalid {form} value ({_one_line(str(exc))})"


def parse_yaml(text: str, source: str, error: ErrorType = TaskrecError) -> Any:
    """The content of the YAML ``text`` (None when empty), read with the safe loader of the
    module doc; ``source`` (the file) starts every error message.

    Raises:
        error: Invalid YAML, an anchor or alias, a duplicate key, a huge integer, or nesting
            deeper than :data:`MAX_DEPTH`.
    """
    try:
        return yaml.load(text, Loader=_SafeLoader)  # a SafeLoader: no Python objects
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = exc.problem or exc.context or "syntax error"
        raise error(f"{source}: invalid YAML{where}: {_one_line(problem)}") from None
    except yaml.YAMLError as exc:
        raise error(f"{source}: invalid YAML ({_one_line(str(exc))})") from None
    except ValueError as exc:
        raise error(_value_error(exc, source, "YAML")) from None
    except RecursionError:
        raise error(f"{source}: nested too deeply (more than {MAX_DEPTH} levels)") from None


class _DuplicateKey(Exception):
    """A JSON object with a key given twice."""


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """``object_pairs_hook`` of :func:`parse_json`: a dict, refusing a duplicate key."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateKey(key)
        out[key] = value
    return out


def _too_deep(content: Any, limit: int = MAX_DEPTH) -> bool:
    """Whether lists and dicts nest more than ``limit`` levels in ``content``."""
    todo: list[tuple[Any, int]] = [(content, 1)]
    while todo:
        value, depth = todo.pop()
        if isinstance(value, dict):
            children: Any = value.values()
        elif isinstance(value, list):
            children = value
        else:
            continue
        if depth > limit:
            return True
        todo.extend((child, depth + 1) for child in children)
    return False


def parse_json(text: str, source: str, error: ErrorType = TaskrecError) -> Any:
    """The content of the JSON ``text``; ``source`` (the file) starts every error message.
    ``NaN`` and ``Infinity`` are read as Python writes them.

    Raises:
        error: Empty or invalid JSON, a duplicate key, a huge integer, or nesting deeper than
            :data:`MAX_DEPTH`.
    """
    if not text.strip():
        raise error(f"{source}: the file is empty")
    try:
        content = json.loads(text, object_pairs_hook=_unique_pairs)
    except json.JSONDecodeError as exc:
        raise error(f"{source}: invalid JSON at line {exc.lineno}: {_one_line(exc.msg)}") from None
    except _DuplicateKey as exc:
        raise error(f"{source}: duplicate key {quoted(exc.args[0])}") from None
    except ValueError as exc:
        raise error(_value_error(exc, source, "JSON")) from None
    except RecursionError:
        raise error(f"{source}: nested too deeply (more than {MAX_DEPTH} levels)") from None
    if _too_deep(content):
        raise error(f"{source}: nested too deeply (more than {MAX_DEPTH} levels)")
    return content


def load_yaml(path: str | Path, error: ErrorType = TaskrecError) -> Any:
    """The content of the YAML file ``path`` (at most :data:`MAX_YAML_BYTES`; None when empty),
    checked as the module doc says."""
    return parse_yaml(read_text(path, error, MAX_YAML_BYTES), str(path), error)


def load_json(path: str | Path, error: ErrorType = TaskrecError) -> Any:
    """The content of the JSON file ``path`` (at most :data:`MAX_TEXT_BYTES`), checked as the
    module doc says."""
    return parse_json(read_text(path, error, MAX_TEXT_BYTES), str(path), error)


def load_data(path: str | Path, error: ErrorType = TaskrecError) -> Any:
    """The content of ``path``: JSON for a ``.json`` suffix (any case), YAML otherwise (of
    which JSON is a subset)."""
    if Path(path).suffix.lower() == ".json":
        return load_json(path, error)
    return load_yaml(path, error)


def is_number(value: Any) -> TypeGuard[float]:
    """Whether ``value`` is a real number (an int or a float, NumPy's too), not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def number_field(
    value: Any, field: str, error: ErrorType = TaskrecError, finite: bool = True
) -> float:
    """``value`` as a float: a real number, finite unless ``finite=False``."""
    if not is_number(value):
        raise error(f"{field}: must be a number, not {quoted(value)}")
    try:
        number = float(value)
    except OverflowError:  # an integer beyond the range of floats
        number = float("inf") if value > 0 else float("-inf")
    if finite and not abs(number) < float("inf"):
        raise error(f"{field}: must be a finite number, not {quoted(value)}")
    return number


def optional_number_field(
    value: Any, field: str, error: ErrorType = TaskrecError, finite: bool = True
) -> float | None:
    """``value`` as a float (:func:`number_field`), or None for None."""
    return None if value is None else number_field(value, field, error, finite)


def integer_field(
    value: Any, field: str, error: ErrorType = TaskrecError, low: int | None = None
) -> int:
    """``value`` as an int (not a bool, nor a float), at least ``low`` when given."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise error(f"{field}: must be an integer, not {quoted(value)}")
    if low is not None and value < low:
        raise error(f"{field}: must be an integer >= {low}, not {quoted(value)}")
    return int(value)


def string_field(value: Any, field: str, error: ErrorType = TaskrecError) -> str:
    """``value``, checked to be a string."""
    if not isinstance(value, str):
        raise error(f"{field}: must be a string, not {quoted(value)}")
    return value


def bool_field(value: Any, field: str, error: ErrorType = TaskrecError) -> bool:
    """``value``, checked to be true or false."""
    if not isinstance(value, bool):
        raise error(f"{field}: must be true or false, not {quoted(value)}")
    return value


def list_field(value: Any, field: str, error: ErrorType = TaskrecError) -> list[Any]:
    """``value``, checked to be a list."""
    if not isinstance(value, list):
        raise error(f"{field}: must be a list, not {quoted(value)}")
    return value


def strings_field(value: Any, field: str, error: ErrorType = TaskrecError) -> list[str]:
    """``value``, checked to be a list of strings."""
    items = list_field(value, field, error)
    for i, item in enumerate(items):
        string_field(item, f"{field}[{i}]", error)
    return list(items)


def numbers_field(
    value: Any,
    field: str,
    error: ErrorType = TaskrecError,
    size: int | None = None,
    bound: float | None = None,
) -> list[float]:
    """``value`` as a flat list of finite floats: ``size`` of them when given, each of
    magnitude at most ``bound`` when given."""
    items = list_field(value, field, error)
    if size is not None and len(items) != size:
        raise error(f"{field}: must have {size} values, not {len(items)}")
    out = [number_field(item, f"{field}[{i}]", error) for i, item in enumerate(items)]
    if bound is not None:
        for i, number in enumerate(out):
            if abs(number) > bound:
                raise error(f"{field}[{i}]: {number:g} is beyond +-{bound:g}")
    return out


def mapping_field(value: Any, field: str, error: ErrorType = TaskrecError) -> dict[str, Any]:
    """``value``, checked to be a mapping with string keys."""
    if not isinstance(value, dict):
        raise error(f"{field}: must be a mapping, not {quoted(value)}")
    for key in value:
        if not isinstance(key, str):
            raise error(f"{field}: keys must be strings, not {quoted(key)}")
    return value
