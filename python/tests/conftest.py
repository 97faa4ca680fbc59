"""Shared fixtures: the repository's files and the command-line binary to cross-check against.

The cross-checks run the `mobman` binary the Rust build made: `MOBMAN_BIN` names it, else
`target/release/mobman` or `target/debug/mobman` of this repository (`cargo build --bin mobman`
makes one). Without one they are skipped, unless `MOBMAN_REQUIRE_CLI=1` (CI) makes that an
error.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import List

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: Every shipped robot: the report's two, the two platforms, the test robots.
ROBOTS = [
    "urdf/report_ch3.urdf",
    "urdf/report_ch4.urdf",
    "urdf/mini_mm.urdf",
    "urdf/big_mm_description/urdf/big_mm.urdf",
    "tests/data/realistic_mm.urdf",
    "tests/data/tiny_platform.urdf",
    "tests/data/tippy_mm.urdf",
]


def _binary() -> Path | None:
    named = os.environ.get("MOBMAN_BIN")
    if named:
        return Path(named)
    for profile in ("release", "debug"):
        candidate = ROOT / "target" / profile / "mobman"
        if candidate.exists():
            return candidate
    return None


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """`cli(*args)`: runs the mobman binary in the repository root, returns (code, out, err)."""
    binary = _binary()
    if binary is None or not binary.exists():
        message = "no mobman binary: set MOBMAN_BIN or run `cargo build --bin mobman`"
        if os.environ.get("MOBMAN_REQUIRE_CLI") == "1":
            pytest.fail(message)
        pytest.skip(message)

    def run(*args: str):
        p = subprocess.run([str(binary), *args], cwd=ROOT, capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """`cli_json(*args)`: the JSON a mobman command prints (it must succeed)."""

    def run(*args: str):
        code, out, err = cli(*args)
        assert code == 0, err
        return json.loads(out)

    return run


def shipped_scenarios() -> List[Path]:
    return sorted((ROOT / "scenarios").glob("*.toml"))
