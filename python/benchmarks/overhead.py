"""The cost of one ``diveplane.run()`` call from Python against the Rust run it wraps.

Times, interleaved so that load on the machine affects all alike:
  - ``diveplane time`` (the CLI's own loop of Scenario::run, no Python), seconds per run;
  - the bare native call (the Rust run plus the pyo3 call, GIL released);
  - ``diveplane.run(scenario)``: the above plus the numpy columns and the summary dict.

    python python/benchmarks/overhead.py [scenario] [--repeat 30] [--cli target/release/diveplane]
"""

import argparse
import json
import statistics
import subprocess
import time
from pathlib import Path

import diveplane

REPO = Path(__file__).resolve().parents[2]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", nargs="?", default=str(REPO / "scenarios/paper/fig3_nominal.toml"))
    p.add_argument("--repeat", type=int, default=30)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--cli", default=str(REPO / "target/release/diveplane"))
    a = p.parse_args()
    s = diveplane.load_scenario(a.scenario)
    s.run()  # warm up
    cli, native, full = [], [], []
    for _ in range(a.rounds):
        out = subprocess.run([a.cli, "time", a.scenario, "--repeat", str(a.repeat)], check=True, capture_output=True)
        cli.append(json.loads(out.stdout)["seconds_per_run"])
        for times, call in ((native, s._native.run), (full, s.run)):
            for _ in range(a.repeat):
                t0 = time.perf_counter()
                call()
                times.append(time.perf_counter() - t0)
    rust = statistics.median(cli)
    med_native, med_full = statistics.median(native), statistics.median(full)
    print(
        json.dumps(
            {
                "scenario": Path(a.scenario).name,
                "runs_each": a.repeat * a.rounds,
                "rust_cli_s_per_run_median_of_rounds": rust,
                "python_native_call_median_s": med_native,
                "python_run_median_s": med_full,
                "overhead_native_s": med_native - rust,
                "overhead_run_s": med_full - rust,
                "overhead_run_percent": 100 * (med_full - rust) / rust,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
