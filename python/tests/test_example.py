"""The example a researcher starts from runs, and draws its figure when matplotlib is there."""

from __future__ import annotations

import subprocess
import sys
from importlib.util import find_spec


def test_compare_plants_runs_the_three_plants_and_draws_them(root, tmp_path):
    out = tmp_path / "compare"
    p = subprocess.run(
        [
            sys.executable,
            str(root / "python/examples/compare_plants.py"),
            str(root / "scenarios/mini_reach.toml"),
            "--duration",
            "0.5",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    assert "against the analytic plant (mini_reach)" in p.stdout
    for plant in ("analytic", "slip", "rapier"):
        assert (out / plant / "log.csv").exists()
        assert (out / plant / "summary.json").exists()
    if find_spec("matplotlib") is None:
        assert "matplotlib is not installed" in p.stdout
    else:
        assert (out / "compare_plants.png").stat().st_size > 10_000


def test_the_readmes_python_snippet_runs(root, monkeypatch):
    text = (root / "README.md").read_text()
    section = text[text.index("## From Python") :]
    start = section.index("```python\n") + len("```python\n")
    code = section[start : section.index("```", start)]
    monkeypatch.chdir(root)
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    sim = namespace["sim"]
    assert sim.t >= 1.0 and sim.failure is None
    assert namespace["run"].failure is None
