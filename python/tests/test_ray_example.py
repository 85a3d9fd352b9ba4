"""The Ray example: a sweep's shards as tasks on a local Ray instance (ray.init(num_cpus=2)),
merged, bit for bit the single-process sweep's table and the CLI's runs.parquet.

Ray is in python/requirements-examples.txt. Without it the test skips, except under CI (CI=true),
where a missing Ray is a failure rather than a silent skip.
"""

import importlib
import importlib.util
import os
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import diveplane

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "ray_sweep.py"


def load_example():
    spec = importlib.util.spec_from_file_location("ray_sweep", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def assert_bit_identical(a: pa.Table, b: pa.Table):
    """Same fields (names, types, nullability), and every column the same values bit for bit:
    floats compared as their 64-bit patterns (NaN payloads and -0.0 included), nulls at the same
    rows. The schemas' key-value metadata is not compared: merge_shards keeps the first shard's
    (its diveplane.rows, last_id, rows_crc32 and fingerprint), not the whole sweep's."""
    assert a.schema.equals(b.schema, check_metadata=False)
    assert a.num_rows == b.num_rows
    for name in a.column_names:
        x, y = a.column(name).combine_chunks(), b.column(name).combine_chunks()
        assert x.type == y.type, name
        assert np.array_equal(x.is_valid().to_numpy(zero_copy_only=False), y.is_valid().to_numpy(zero_copy_only=False)), name
        if pa.types.is_floating(x.type):
            assert x.type == pa.float64(), name
            bits_x = np.asarray(x.fill_null(0.0)).view(np.uint64)
            bits_y = np.asarray(y.fill_null(0.0)).view(np.uint64)
            assert np.array_equal(bits_x, bits_y), name
        else:
            assert x.equals(y), name


def test_ray_shards_merge_to_the_single_process_sweep(repo, cli_bench_1000, tmp_path, monkeypatch, capsys):
    if not os.environ.get("CI"):
        pytest.importorskip("ray", reason="pip install -r python/requirements-examples.txt")
    importlib.import_module("ray")
    monkeypatch.setenv("RAY_USAGE_STATS_ENABLED", "0")  # no report leaves the machine
    # Ray's workers get the driver's working folder on sys.path; python/ would shadow the
    # installed package with the uncompiled source folder, so run from elsewhere.
    monkeypatch.chdir(tmp_path)
    example = load_example()
    spec = repo / "sweeps/bench_1000.toml"
    out = tmp_path / "merged.parquet"
    # (The example's --check would run the single-process sweep once more; the test does it below.)
    merged = example.main([str(spec), "--cpus", "2", "--shards", "5", "--out", str(out)])
    assert "2000 runs in 5 shards on 2 local CPUs" in capsys.readouterr().out

    single = diveplane.sweep(spec, threads=2)
    assert merged.num_rows == single.num_rows == 2000
    assert merged.column("run_id").to_pylist() == list(range(2000))
    assert_bit_identical(merged, single)
    assert_bit_identical(merged, pq.read_table(cli_bench_1000 / "runs.parquet"))
    assert_bit_identical(pq.read_table(out), single)


def test_the_bit_comparison_sees_a_changed_bit():
    """assert_bit_identical is not Table.equals: it tells NaN payloads and -0.0 apart."""
    a = pa.table({"run_id": [0, 1], "x": [0.0, float("nan")]})
    assert_bit_identical(a, a)
    for other in ([-0.0, float("nan")], [0.0, np.frombuffer(np.uint64(0x7FF8000000000001).tobytes(), np.float64)[0]], [0.0, None]):
        with pytest.raises(AssertionError):
            assert_bit_identical(a, pa.table({"run_id": [0, 1], "x": other}))
