"""Runs a diveplane sweep's shards as Dask tasks and merges them into the table of the
single-process sweep.

Each task runs ``diveplane.sweep(spec, shard=(k, n))``: the ids with ``id % n == k``. A run's
result depends only on the sweep file and its id, so the shards can run anywhere, in any
order, and :func:`diveplane.merge_shards` puts the rows back in ``run_id`` order, checking
that every id appears exactly once. The tasks return pyarrow Tables, so no shared output
folder is needed; only the input files (sweep, base scenario, vehicle) must be readable
where the tasks run.

    python examples/dask_sweep.py ../sweeps/bench_1000.toml --workers 2 --shards 8 --out merged.parquet

On a real cluster, connect a ``distributed.Client`` to its scheduler instead of starting a
``LocalCluster`` (see docs/python.md); the same :func:`dask_sweep` runs unchanged.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import diveplane


def run_shard(spec: str, index: int, count: int, threads: int = 1):
    """One task: shard ``index`` of ``count`` of the sweep file ``spec``."""
    return diveplane.sweep(spec, shard=(index, count), threads=threads)


def dask_sweep(client, spec: str | Path, shards: int, threads_per_task: int = 1):
    """Runs ``spec`` as ``shards`` Dask tasks on ``client`` and returns the merged Table."""
    spec = str(Path(spec).resolve())
    futures = [
        client.submit(run_shard, spec, k, shards, threads_per_task, key=f"diveplane-shard-{k}-of-{shards}", pure=False)
        for k in range(shards)
    ]
    return diveplane.merge_shards(client.gather(futures))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("spec", help="sweep file")
    parser.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    parser.add_argument("--shards", type=int, default=None, help="tasks (default 4 per worker)")
    parser.add_argument("--out", type=Path, default=None, help="write the merged table to this Parquet file")
    parser.add_argument("--check", action="store_true", help="also run the sweep in one process and compare")
    args = parser.parse_args(argv)

    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as e:
        raise SystemExit(f'{e}: this example needs dask: pip install "./python[dask]" (or "./python[all]")') from None

    shards = args.shards or 4 * args.workers
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            t0 = time.perf_counter()
            merged = dask_sweep(client, args.spec, shards)
            elapsed = time.perf_counter() - t0
    print(f"{merged.num_rows} runs in {shards} shards on {args.workers} workers: {elapsed:.2f} s")
    if args.out is not None:
        import pyarrow.parquet as pq

        pq.write_table(merged, args.out)
    if args.check:
        single = diveplane.sweep(args.spec)
        same = merged.equals(single)
        print("identical to the single-process sweep" if same else "DIFFERENT from the single-process sweep")
        if not same:
            raise SystemExit(1)
    return merged


if __name__ == "__main__":
    main()
