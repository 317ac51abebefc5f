"""The README's Python examples run: every ```python block of README.md is executed, in order, in
one namespace (later blocks may use names from earlier ones), in a temporary working directory."""

from __future__ import annotations

import os
import re
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

README = Path(__file__).resolve().parents[2] / "README.md"
BLOCK = re.compile(r"^```python[^\n]*\n(.*?)^```", re.S | re.M)


def python_blocks() -> list[str]:
    return BLOCK.findall(README.read_text()) if README.is_file() else []


def test_readme_python_examples_run(tmp_path: Path) -> None:
    blocks = python_blocks()
    if not blocks:
        pytest.skip(f"{README.name} has no ```python block to execute")
    namespace: dict[str, object] = {"__name__": "__readme__"}
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        for i, code in enumerate(blocks):
            exec(compile(code, f"README.md python block {i + 1}", "exec"), namespace)  # noqa: S102
    finally:
        os.chdir(cwd)


def test_block_extraction() -> None:
    text = "x\n```python\na = 1\n```\n```sh\nls\n```\n```python\nb = a + 1\n```\n"
    assert BLOCK.findall(text) == ["a = 1\n", "b = a + 1\n"]
