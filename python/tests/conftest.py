"""Shared fixtures: a place to record numbers the closing report quotes (printed in the summary)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

_RECORDED: dict[str, Any] = {}


@pytest.fixture(scope="session")
def record(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    """`record(name, value)`: keep a number, write all of them to `<basetemp>/quadctl-results.json`."""
    out = Path(tmp_path_factory.getbasetemp()) / "quadctl-results.json"

    def _record(name: str, value: Any) -> None:
        _RECORDED[name] = value
        out.write_text(json.dumps(_RECORDED, indent=2, sort_keys=True))
        print(f"quadctl result: {name} = {value}  ({out})")

    return _record


def pytest_terminal_summary(terminalreporter: Any) -> None:
    if _RECORDED:
        terminalreporter.section("quadctl recorded results")
        for name, value in sorted(_RECORDED.items()):
            terminalreporter.write_line(f"{name} = {value}")
