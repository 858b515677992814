"""The README's Python quick start, run as written (its printed values
checked against the comments beside them)."""

import os
import re

import numpy as np
import pytest

README = os.path.join(os.path.dirname(__file__), "..", "..", "README.md")


def python_blocks():
    with open(README, encoding="utf-8") as f:
        text = f.read()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def test_the_readme_quick_start_runs(tmp_path, monkeypatch, capsys):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    blocks = python_blocks()
    assert len(blocks) == 1, f"{len(blocks)} Python blocks in the README"
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks[0], "README.md", "exec"), {})
    printed = capsys.readouterr().out.split("\n")
    status, mid = printed[0].split(" ", 1)
    assert status == "0"
    # u(1/2) of Bratu's lower solution at lambda = 1 is 0.1405 (the
    # README's comment), u'(1/2) = 0 by symmetry.
    values = np.array([float(v) for v in mid.strip("[] ").split()])
    assert abs(values[0] - 0.1405) < 1e-4 and abs(values[1]) < 1e-8
    assert abs(float(printed[1]) - 3.513830719125161) < 1e-9
    assert (tmp_path / "bratu.json").exists()
