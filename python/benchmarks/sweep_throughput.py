"""Sweep throughput from Python (runs/s) against ``diveplane sweep`` on the same file, at
1 and 2 threads, interleaved so that load on the machine affects both alike.

    python python/benchmarks/sweep_throughput.py [sweep] [--cli target/release/diveplane]
"""

import argparse
import json
import subprocess
import tempfile
import time
from pathlib import Path

import diveplane

REPO = Path(__file__).resolve().parents[2]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sweep", nargs="?", default=str(REPO / "sweeps/bench_1000.toml"))
    p.add_argument("--cli", default=str(REPO / "target/release/diveplane"))
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    a = p.parse_args()
    out = {}
    for threads in a.threads:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            subprocess.run(
                [a.cli, "sweep", a.sweep, "--out", f"{tmp}/cli", "--threads", str(threads)],
                check=True,
                capture_output=True,
            )
            cli_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        rows = diveplane.sweep(a.sweep, threads=threads).num_rows
        py_s = time.perf_counter() - t0
        out[f"threads_{threads}"] = {
            "runs": rows,
            "python_s": py_s,
            "python_runs_per_s": rows / py_s,
            "cli_s": cli_s,
            "cli_runs_per_s": rows / cli_s,
        }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
