"""log.parquet (issue 37): pandas, polars and pyarrow read a run's Parquet log directly, its
values equal the run's log bit for bit, its metadata carries every column's unit and kind, and
mobman.read_log reads a folder from it where the CSV is gone."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import mobman

# CI installs the readers (.ci/run): there this test must run, not skip.
if os.environ.get("MOBMAN_REQUIRE_CLI"):
    import pandas as pd
    import polars as pl
    import pyarrow.parquet as pq
else:
    pd = pytest.importorskip("pandas")
    pl = pytest.importorskip("polars")
    pq = pytest.importorskip("pyarrow.parquet")

ROOT = Path(__file__).resolve().parents[2]
CH4 = ROOT / "scenarios/ch4_sim1.toml"


def test_pandas_polars_and_pyarrow_read_the_parquet_log_bit_for_bit(tmp_path):
    run = mobman.run(mobman.Scenario.load(CH4, overrides={"duration": 0.5}), "slip")
    folder = run.save(tmp_path / "run", plots=False, parquet=True)
    path = folder / "log.parquet"
    expected = run.log
    frame = pd.read_parquet(path)
    assert list(frame.columns) == run.columns
    for name in run.columns:
        assert frame[name].to_numpy().tobytes() == expected[name].tobytes(), name
    lazy = pl.read_parquet(path)
    assert lazy.columns == run.columns
    assert lazy["base_yaw"].to_numpy().tobytes() == expected["base_yaw"].tobytes()
    # Units and kinds: the whole signal schema in the file's metadata, and a unit per column.
    meta = pq.read_metadata(path).metadata
    signals = json.loads(meta[b"mobman.signals"])["signals"]
    assert [s["name"] for s in signals] == run.columns
    assert meta[b"mobman.unit.t"] == b"s"
    assert all(pq.read_schema(path).field(n).type == "double" for n in run.columns)
    # A folder with only its Parquet log reads back as the run.
    (folder / "log.csv").unlink()
    again = mobman.read_log(folder)
    assert all(again[n].tobytes() == expected[n].tobytes() for n in run.columns)


def test_the_command_line_writes_it_and_a_broken_file_is_a_clear_error(tmp_path):
    binary = os.environ.get("MOBMAN_BIN")
    if not binary:
        pytest.skip("MOBMAN_BIN names the mobman binary")
    out = tmp_path / "ch4"
    subprocess.run([binary, "run", str(CH4), "--out", str(out), "--no-plots", "--parquet",
                    "--set", "duration=1.0"], check=True, capture_output=True)
    csv = pd.read_csv(out / "log.csv", float_precision="round_trip")
    frame = pd.read_parquet(out / "log.parquet")
    np.testing.assert_array_equal(frame.to_numpy(), csv.to_numpy())
    data = (out / "log.parquet").read_bytes()
    (out / "log.parquet").write_bytes(data[: len(data) // 2])
    (out / "log.csv").unlink()
    with pytest.raises(mobman.Error, match="log.parquet"):
        mobman.read_log(out)
