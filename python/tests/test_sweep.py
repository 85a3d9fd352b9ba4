"""sweep() against ``diveplane sweep``: the 2,000 runs of sweeps/bench_1000.toml row for row,
shards, dict specs, bad options and Ctrl-C."""

import threading
import time
import _thread
try:
    import tomllib
except ImportError:  # Python < 3.11: the same parser as a package
    import tomli as tomllib

import pyarrow.parquet as pq
import pytest

import diveplane


def test_bench_1000_equals_cli_runs_parquet(repo, cli_bench_1000, tmp_path):
    cli = pq.read_table(cli_bench_1000 / "runs.parquet")
    assert cli.num_rows == 2000
    table = diveplane.sweep(repo / "sweeps/bench_1000.toml", threads=2, out=tmp_path / "py")
    assert table.schema.equals(cli.schema)
    assert table.equals(cli)
    # Same library code, same writer: the file is the CLI's, byte for byte.
    assert (tmp_path / "py" / "runs.parquet").read_bytes() == (cli_bench_1000 / "runs.parquet").read_bytes()
    assert (tmp_path / "py" / "summary.json").read_text() == (cli_bench_1000 / "summary.json").read_text()
    assert set(table.column("status").to_pylist()) <= {"ok", "diverged", "controller_failed", "error"}
    # One thread gives the same rows.
    assert diveplane.sweep(repo / "sweeps/bench_1000.toml", threads=1).equals(cli)


def test_shards_merge_to_the_whole(repo, cli_bench_1000):
    cli = pq.read_table(cli_bench_1000 / "runs.parquet")
    parts = [diveplane.sweep(repo / "sweeps/bench_1000.toml", threads=2, shard=f"{k}/3") for k in range(3)]
    assert [p.num_rows for p in parts] == [667, 667, 666]
    assert all(all(i % 3 == k for i in p.column("run_id").to_pylist()) for k, p in enumerate(parts))
    assert diveplane.merge_shards(parts).equals(cli)
    assert diveplane.merge_shards(parts[::-1], total=2000).equals(cli)
    with pytest.raises(diveplane.DiveplaneError, match="not the sweep's 2000"):
        diveplane.merge_shards(parts[:2], total=2000)
    with pytest.raises(diveplane.DiveplaneError, match="every run id exactly once"):
        diveplane.merge_shards(parts[:2])
    with pytest.raises(diveplane.DiveplaneError, match="every run id exactly once"):
        diveplane.merge_shards([parts[0], parts[0], parts[1], parts[2]])


def test_a_dict_spec_equals_the_file(repo, cli_bench_1000):
    path = repo / "sweeps/bench_1000.toml"
    d = tomllib.loads(path.read_text())
    d["samples"] = 50
    table = diveplane.sweep(d, base_dir=path.parent, threads=2)
    cli = pq.read_table(cli_bench_1000 / "runs.parquet")
    # Sample m's values depend only on (seed, m), so the first 100 runs are the CLI's.
    assert table.num_rows == 100
    assert table.equals(cli.slice(0, 100))


def test_bad_sweep_input(repo, tmp_path):
    path = repo / "sweeps/bench_1000.toml"
    d = tomllib.loads(path.read_text())
    del d["seed"]
    with pytest.raises(diveplane.DiveplaneError, match=r"<dict>.*missing field `seed`") as e:
        diveplane.sweep(d, base_dir=path.parent)
    assert "sweep.toml" not in str(e.value)
    with pytest.raises(diveplane.DiveplaneError, match="threads must be between 1 and 1024"):
        diveplane.sweep(path, threads=0)
    with pytest.raises(diveplane.DiveplaneError, match=r"0 <= K < N"):
        diveplane.sweep(path, shard=(3, 2))
    with pytest.raises(diveplane.DiveplaneError, match=r"'K/N' or \(K, N\)"):
        diveplane.sweep(path, shard="half")
    with pytest.raises(diveplane.DiveplaneError, match=r"missing.toml: cannot read file"):
        diveplane.sweep(tmp_path / "missing.toml")
    (tmp_path / "used").mkdir()
    (tmp_path / "used" / "runs.parquet").write_bytes(b"")
    with pytest.raises(diveplane.DiveplaneError, match="already holds sweep output"):
        diveplane.sweep(path, out=tmp_path / "used")


def test_ctrl_c_stops_the_sweep_and_resume_finishes_it(repo, cli_bench_1000, tmp_path):
    path = repo / "sweeps/bench_1000.toml"
    out = tmp_path / "interrupted"
    # Ctrl-C in a notebook arrives as a pending KeyboardInterrupt in the main thread.
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        diveplane.sweep(path, threads=2, out=out)
    stopped_after = time.perf_counter() - t0
    timer.join()
    # It stopped after the batch in flight (batch_size 500 of 2,000): some batches are
    # on disk, the sweep is not finished.
    parts = sorted((out / "parts").glob("batch-*.parquet"))
    assert 1 <= len(parts) < 4, parts
    assert not (out / "runs.parquet").exists()
    assert stopped_after < 30
    resumed = diveplane.sweep(path, threads=2, out=out, resume=True)
    assert resumed.equals(pq.read_table(cli_bench_1000 / "runs.parquet"))


def test_sweep_releases_the_gil(repo):
    path = repo / "sweeps/bench_1000.toml"
    d = tomllib.loads(path.read_text())
    d["samples"] = 100
    ticks = 0
    done = threading.Event()

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1

    t = threading.Thread(target=count)
    t.start()
    start = ticks
    diveplane.sweep(d, base_dir=path.parent, threads=1)
    during = ticks - start
    done.set()
    t.join()
    # The calling thread waits with the GIL released, so this thread counts meanwhile.
    assert during > 1000, during


def test_parameter_columns_hold_what_the_run_used_and_seeds_are_integers(repo):
    import pyarrow as pa

    spec = {
        "name": "cols",
        "base": str(repo / "sweeps/base_fig3_waves.toml"),
        "samples": 2,
        "seed": 3,
        "parameter": [{"name": "plant.z_delta", "distribution": "uniform", "mode": "relative", "low": -0.25, "high": 0.25}],
        "grid": [{"name": "sea.seed", "mode": "absolute", "values": [1, 2]}],
    }
    table = diveplane.sweep(spec, threads=1)
    assert pa.types.is_int64(table.schema.field("sea_seed").type)
    assert table.column("sea_seed").to_pylist() == [1, 2, 1, 2]
    # The factor on the nominal Z_delta, not the relative draw.
    assert all(0.75 <= f <= 1.25 for f in table.column("plant_z_delta").to_pylist())
