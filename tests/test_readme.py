"""The README's Python API example runs as written (from the repository root)."""

from __future__ import annotations

import os
import re

from .conftest import ROOT


def python_blocks(section: str) -> list[str]:
    text = (ROOT / "README.md").read_text()
    body = text.split(f"## {section}\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", body, re.S)


def test_readme_python_api_example_runs(capsys):
    blocks = python_blocks("Python API")
    assert len(blocks) == 1
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        exec(compile(blocks[0], "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "True 33 requirements" in out
    assert "refused: tolerance: hinf takes no option 'tolerance'" in out
