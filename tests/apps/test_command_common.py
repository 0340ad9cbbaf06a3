"""The helpers the subcommands share: the ``--contacts`` argument and the activity indicator."""

from __future__ import annotations

import argparse

import pytest

from taskrec.apps.commands.common import contacts_argument, optional_path, with_indicator
from taskrec.errors import TaskrecError


def test_contacts_argument() -> None:
    assert contacts_argument(None) is None  # detect
    assert contacts_argument(" None ") == []  # no contact
    assert contacts_argument("left_foot, right_foot") == ["left_foot", "right_foot"]
    with pytest.raises(TaskrecError, match="empty frame name"):
        contacts_argument("left_foot,,right_foot")


def test_with_indicator_returns_the_work_and_keeps_quiet_output_empty(
    capsys: pytest.CaptureFixture[str],
) -> None:
    args = argparse.Namespace(quiet=True)
    assert with_indicator(args, "adding", lambda a, b: a + b, 2, 3) == 5
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_optional_path() -> None:
    assert optional_path(None) is None and optional_path("") is None
    assert str(optional_path("a/b.json")) == "a/b.json"
