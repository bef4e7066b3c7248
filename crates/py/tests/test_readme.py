"""The README's Python example runs as written (from the repository root)."""
import os
import re

from conftest import ROOT


def test_readme_example_runs(capsys):
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Python\n"):text.index("## Status\n")]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1
    cwd = os.getcwd()
    try:
        os.chdir(ROOT)
        exec(compile(blocks[0], "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "proposed" in out and "force error RMS" in out and "coupling" in out
