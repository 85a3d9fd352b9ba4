"""The Dask example: shards as tasks on a LocalCluster, merged, equal to the single-process
sweep and to the CLI's runs.parquet."""

import importlib.util
from pathlib import Path

import pyarrow.parquet as pq
import pytest

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "dask_sweep.py"


def load_example():
    spec = importlib.util.spec_from_file_location("dask_sweep", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_dask_shards_merge_to_the_single_process_sweep(repo, cli_bench_1000, tmp_path):
    pytest.importorskip("dask.distributed")
    example = load_example()
    out = tmp_path / "merged.parquet"
    merged = example.main([str(repo / "sweeps/bench_1000.toml"), "--workers", "2", "--shards", "5", "--out", str(out), "--check"])
    cli = pq.read_table(cli_bench_1000 / "runs.parquet")
    assert merged.num_rows == 2000
    assert merged.equals(cli)
    assert pq.read_table(out).equals(cli)
