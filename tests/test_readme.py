"""The README's Python tour runs as written."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_python_tour_runs(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README has a Python tour"
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["score"] > 0
    assert len(namespace["result"].plan) == 2
    assert (tmp_path / "plan.png").stat().st_size > 0
