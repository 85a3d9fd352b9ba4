"""The cost of a depth law written in Python against a law in Rust, per run, in one process.

On scenarios/comparison/lqi.toml (the physical vehicle, 40 s, RK4 at 1 ms, the 40 mm camber
limit and its reference governor), interleaved so that load on the machine affects all alike:
  - the scenario's own Rust LQI (``diveplane.run(s)``, GIL released);
  - python/examples/lqr_law.py's LQR with integral action in Python (``depth_law=``);
  - a Python law that returns 0.0 at once: the cost of the plumbing alone.
Each Python run includes the governor's probe run on the law (the Rust run's was done when
the scenario was loaded). Prints the medians and the law's calls per run.

    python python/benchmarks/python_law.py [--repeat 5]
"""

import argparse
import datetime
import importlib.util
import statistics
import time
from pathlib import Path

import diveplane

REPO = Path(__file__).resolve().parents[2]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=5)
    a = p.parse_args()
    spec = importlib.util.spec_from_file_location("lqr_law", REPO / "python/examples/lqr_law.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    s = diveplane.load_scenario(REPO / "scenarios/comparison/lqi.toml")
    lqr = example.LqrDepthLaw(example.design()[0])

    class Counting:
        name = "zero"
        calls = 0

        def command(self, inp):
            Counting.calls += 1
            return 0.0

    cases = {"rust lqi": lambda: diveplane.run(s), "python lqr": lambda: diveplane.run(s, depth_law=lqr), "python zero": lambda: diveplane.run(s, depth_law=Counting())}
    times = {k: [] for k in cases}
    for _ in range(a.repeat):
        for k, f in cases.items():
            t0 = time.perf_counter()
            f()
            times[k].append(time.perf_counter() - t0)
    calls = Counting.calls / a.repeat
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"{datetime.date.today()}, median of {a.repeat}, {s.name}:")
    for k, v in med.items():
        print(f"  {k:12s} {1e3 * v:8.1f} ms per run")
    print(f"  python lqr / rust lqi: {med['python lqr'] / med['rust lqi']:.0f}x; {calls:.0f} law calls per run, "
          f"{1e6 * med['python lqr'] / calls:.2f} us per call (zero law: {1e6 * med['python zero'] / calls:.2f} us)")


if __name__ == "__main__":
    main()
