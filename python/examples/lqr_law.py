"""A depth law written in Python: an LQR with integral action, designed with python-control
on diveplane's linear model of the physical vehicle, flown through ``diveplane.run`` in the
closed loop of a JONSWAP sea scenario (scenarios/seas/physical_small.toml: Hs 0.2 m, Tp 3 s,
head sea), with that scenario's 40 mm camber limit, its servo and its reference governor
(designed again on this law). Only the law is Python.

The physical vehicle is minimum phase, so it has no dorsal-only design (mu1, mu2 and C~ are
NaN); ``diveplane.analyze`` still gives the linear model of Eq. (40), A and b in the state
order (z, w, q, theta), and ``to_statespace()`` the same model as a python-control
``StateSpace`` from the camber delta (m) to the depth z (m).

    python python/examples/lqr_law.py            # from the repository root
"""

from __future__ import annotations

import sys
from pathlib import Path

import control
import numpy as np

import diveplane

REPO = Path(__file__).resolve().parents[2]
VEHICLE = REPO / "vehicles" / "physical.toml"
SCENARIO = REPO / "scenarios" / "seas" / "physical_small.toml"

# Bryson's rule: each weight is 1 / (largest acceptable value)^2, for the depth error (m),
# w (m/s), q (rad/s), theta (rad) and the integral of the depth error (m s), and for the
# camber (m), the fin's 40 mm.
LARGEST = {"z": 0.05, "w": 0.5, "q": 1.0, "theta": 0.2, "integral": 0.1}
CAMBER_MAX_M = 0.04


def design(vehicle: Path = VEHICLE) -> tuple[np.ndarray, np.ndarray]:
    """The LQR gains K (1 x 5) on (z - y_r, w, q, theta, integral of z - y_r), and the
    closed-loop poles of the design model."""
    plant = diveplane.analyze(vehicle).to_statespace()  # delta -> z, states (z, w, q, theta)
    # Integral action: one more state, the integral of the depth (output) error.
    a = np.block([[plant.A, np.zeros((4, 1))], [plant.C, np.zeros((1, 1))]])
    b = np.vstack([plant.B, np.zeros((1, 1))])
    q = np.diag([1.0 / v**2 for v in LARGEST.values()])
    r = np.array([[1.0 / CAMBER_MAX_M**2]])
    k, _, poles = control.lqr(a, b, q, r)
    return np.asarray(k).ravel(), poles


class LqrDepthLaw:
    """``delta = -K [z - y_r, w, q, theta, integral]``: the diveplane ``DepthLaw`` shape.

    ``aux_names`` declares the law's own continuous state (the loop integrates it with the
    plant); ``command`` gets a :class:`diveplane.DepthInput` and returns the camber and the
    rate of that state.
    """

    name = "lqr_python"
    aux_names = ("lqr_depth_error_integral",)

    def __init__(self, gains):
        # Plain floats: the law runs at every integrator stage (about 236,000 calls in a 40 s run at a 1 ms step, the governor's probe run included).
        self.k = [float(g) for g in gains]

    def command(self, inp: diveplane.DepthInput):
        k = self.k
        e = inp.z - inp.y_r
        delta = -(k[0] * e + k[1] * inp.w + k[2] * inp.q + k[3] * inp.theta + k[4] * inp.aux[0])
        return delta, (e,)


def fly(scenario: Path = SCENARIO) -> diveplane.RunResult:
    """Designs the law and flies it on `scenario`."""
    gains, _ = design()
    return diveplane.run(diveplane.load_scenario(scenario), depth_law=LqrDepthLaw(gains))


def main() -> int:
    gains, poles = design()
    print("K =", np.array2string(gains, precision=4), " closed-loop poles:", np.array2string(np.sort_complex(poles), precision=3))
    r = fly()
    tail = r.time >= r.time[-1] - 20.0
    z = r["z_m"][tail]
    print(
        f"{r.scenario.name}: mean depth over the last 20 s {z.mean():.4f} m, "
        f"oscillation {1e3 * (z.max() - z.min()):.1f} mm peak to peak, "
        f"peak camber {np.abs(r['delta_mm']).max():.1f} mm (limit {1e3 * CAMBER_MAX_M:.0f} mm), "
        f"settling time {r.summary['settling_time_s']} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
