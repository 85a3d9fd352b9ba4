"""Runs a diveplane sweep's shards as Ray tasks and merges them into the table of the
single-process sweep.

As python/examples/dask_sweep.py, with Ray: each task runs ``diveplane.sweep(spec, shard=(k, n))``
(the ids with ``id % n == k``) and returns a pyarrow Table; :func:`diveplane.merge_shards` puts
the rows back in ``run_id`` order and checks that every id appears exactly once. A run's result
depends only on the sweep file and its id, so the merged table is the single-process sweep's,
value for value. Only the input files (sweep, base scenario, vehicle) must be readable where the
tasks run.

    python python/examples/ray_sweep.py sweeps/bench_1000.toml --cpus 2 --shards 8 --out merged.parquet

Run it from the repository root (or anywhere but python/): Ray puts the driver's working folder on
its workers' sys.path, and in python/ that is the source package, which has no compiled module
(the workers then fail with "No module named 'diveplane._native'").

Without ``--address`` it starts a local Ray instance with ``--cpus`` CPUs (and no dashboard) and
stops it at the end; with ``--address auto`` (or ``ray://...``) it joins a running cluster, and the
same :func:`ray_sweep` runs unchanged (see docs/python.md). Ray's usage statistics are turned off
unless ``RAY_USAGE_STATS_ENABLED`` is set.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import diveplane


def run_shard(spec: str, index: int, count: int, threads: int = 1):
    """One task: shard ``index`` of ``count`` of the sweep file ``spec``."""
    return diveplane.sweep(spec, shard=(index, count), threads=threads)


def ray_sweep(spec: str | Path, shards: int, threads_per_task: int = 1):
    """Runs ``spec`` as ``shards`` Ray tasks on the connected Ray instance and returns the merged
    Table. Each task reserves ``threads_per_task`` CPUs, so Ray runs no more tasks at once than
    the cluster has cores."""
    import ray

    spec = str(Path(spec).resolve())
    task = ray.remote(num_cpus=threads_per_task)(run_shard)
    refs = [task.options(name=f"diveplane-shard-{k}-of-{shards}").remote(spec, k, shards, threads_per_task) for k in range(shards)]
    return diveplane.merge_shards(ray.get(refs))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("spec", help="sweep file")
    parser.add_argument("--cpus", type=int, default=2, help="CPUs of the local Ray instance (default 2)")
    parser.add_argument("--address", default=None, help="join this Ray cluster (e.g. auto) instead of starting one")
    parser.add_argument("--shards", type=int, default=None, help="tasks (default 4 per CPU)")
    parser.add_argument("--out", type=Path, default=None, help="write the merged table to this Parquet file")
    parser.add_argument("--check", action="store_true", help="also run the sweep in one process and compare")
    args = parser.parse_args(argv)

    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    try:
        import ray
    except ImportError as e:
        raise SystemExit(f"{e}: this example needs ray: pip install -r python/requirements-examples.txt") from None

    shards = args.shards or 4 * args.cpus
    t0 = time.perf_counter()
    if args.address is None:
        ray.init(num_cpus=args.cpus, include_dashboard=False)
    else:
        ray.init(address=args.address)
    try:
        t1 = time.perf_counter()
        merged = ray_sweep(args.spec, shards)
        elapsed = time.perf_counter() - t1
    finally:
        ray.shutdown()
    where = f"{args.cpus} local CPUs" if args.address is None else args.address
    print(f"{merged.num_rows} runs in {shards} shards on {where}: {elapsed:.2f} s (Ray start and stop included: {time.perf_counter() - t0:.2f} s)")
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
