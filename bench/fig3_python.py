"""The fig3_nominal closed loop (Eq. 1 plant, Eq. 56 dorsal-only law, 4th-order command)
written again in Python, the way a user of SciPy or python-control would, from the model
constants `diveplane export-model` prints. Lie derivatives use the same nested forward-mode
dual numbers as the Rust code, so both implement one model and one controller.

Usage: fig3_python.py MODEL_JSON OURS_CSV OURS_SECONDS
"""
import csv
import json
import math
import sys
import time

import numpy as np


class D:
    """Dual number re + eps*e; re and eps may themselves be D (nesting)."""

    __slots__ = ("re", "eps")

    def __init__(self, re, eps=0.0):
        self.re, self.eps = re, eps

    def __add__(self, o):
        return D(self.re + o.re, self.eps + o.eps) if isinstance(o, D) else D(self.re + o, self.eps)

    __radd__ = __add__

    def __sub__(self, o):
        return D(self.re - o.re, self.eps - o.eps) if isinstance(o, D) else D(self.re - o, self.eps)

    def __rsub__(self, o):
        return D(o - self.re, -self.eps)

    def __mul__(self, o):
        if isinstance(o, D):
            return D(self.re * o.re, self.re * o.eps + self.eps * o.re)
        return D(self.re * o, self.eps * o)

    __rmul__ = __mul__

    def __truediv__(self, o):
        if isinstance(o, D):
            r = self.re / o.re
            return D(r, (self.eps - r * o.eps) / o.re)
        return D(self.re / o, self.eps / o)

    def __neg__(self):
        return D(-self.re, -self.eps)


def value(x):
    while isinstance(x, D):
        x = x.re
    return x


def sin_cos(x):
    if isinstance(x, D):
        s, c = sin_cos(x.re)
        return D(s, x.eps * c), D(c, -(x.eps * s))
    return math.sin(x), math.cos(x)


GAUSS3 = ((-0.7745966692414834, 5.0 / 9.0), (0.0, 8.0 / 9.0), (0.7745966692414834, 5.0 / 9.0))


def crossflow(stations, w, q):
    """(∫ b u|u| dx, ∫ x b u|u| dx), u = w - x q, exact for piecewise-linear b."""
    force = moment = 0.0
    root = w / q if value(q) != 0.0 else None
    for (xa, ba), (xb, bb) in zip(stations[:-1], stations[1:]):
        slope = (bb - ba) / (xb - xa)
        pieces = [(xa, root), (root, xb)] if root is not None and xa < value(root) < xb else [(xa, xb)]
        for lo, hi in pieces:
            half = (hi - lo) * 0.5
            mid = (hi + lo) * 0.5
            sign = -1.0 if value(w - mid * q) < 0.0 else 1.0
            for node, weight in GAUSS3:
                x = mid + half * node
                b = (x - xa) * slope + ba
                u = w - x * q
                term = b * u * u * (sign * weight) * half
                force = force + term
                moment = moment + x * term
    return force, moment


def rhs(m, x, heave=0.0, pitch=0.0):
    _, w, q, theta = x
    cf, cm = crossflow(m["stations"], w, q)
    zg = m["z_gb"]
    h = w * m["z_w"] + q * m["z_q_net"] + q * q * (m["mass"] * zg) - cf * m["half_rho_cd"] + heave
    s, c = sin_cos(theta)
    restoring = c * m["x_gb"] + s * m["z_gb"]
    p = w * m["m_w"] + q * m["m_q_net"] - w * q * (m["mass"] * zg) + cm * m["half_rho_cd"] - restoring * m["weight"] + pitch
    mi = m["mass_inv"]
    wdot = h * mi[0][0] + p * mi[0][1]
    qdot = h * mi[1][0] + p * mi[1][1]
    zdot = -(s * m["speed"]) + w * c
    return [zdot, wdot, qdot, q]


def dot(c, v):
    acc = 0.0
    for ci, vi in zip(c, v):
        acc = acc + vi * ci
    return acc


class Loop:
    def __init__(self, model):
        self.plant = model["plant"]
        ctrl = model["controller"]
        self.nominal, self.c, self.b = ctrl["nominal"], ctrl["c_tilde"], ctrl["b"]
        self.l0, self.l1, self.l2 = ctrl["lambda"]
        self.k1, self.k2, self.eps = ctrl["k1"], ctrl["k2"], ctrl["epsilon"]
        cmd = model["command"]
        self.lam, self.y0, self.zs = cmd["lambda_c"], cmd["initial_depth"], cmd["target_depth"]

    def reference(self, t):
        e0, lam = self.y0 - self.zs, self.lam
        tau = lam * max(t, 0.0)
        ex = math.exp(-tau)
        t2, t3 = tau * tau, tau ** 3
        return (self.zs + e0 * ex * (1 + tau + t2 / 2 + t3 / 6), -e0 * lam * ex * t3 / 6,
                -e0 * lam ** 2 * ex * (t2 / 2 - t3 / 6), -e0 * lam ** 3 * ex * (tau - t2 + t3 / 6))

    def xi3(self, x):
        f = rhs(self.nominal, x)
        return dot(self.c, rhs(self.nominal, [D(xi, fi) for xi, fi in zip(x, f)])).eps

    def camber(self, t, x, integral):
        f = rhs(self.nominal, x)
        along_f = self.xi3([D(xi, fi) for xi, fi in zip(x, f)])
        along_b = self.xi3([D(xi, bi) for xi, bi in zip(x, self.b)])
        xi = (dot(self.c, x), dot(self.c, f), along_f.re)
        r = self.reference(t)
        e = (xi[0] - r[0], xi[1] - r[1], xi[2] - r[2])
        s = e[2] + self.l2 * e[1] + self.l1 * e[0] + self.l0 * integral
        sw = max(-1.0, min(1.0, s / self.eps))
        v = -along_f.eps + r[3] - self.l2 * e[2] - self.l1 * e[1] - self.l0 * e[0] - self.k1 * s - self.k2 * sw
        return v / along_b.eps, xi[0] - r[0]

    def f(self, t, y):
        x = list(y[:4])
        delta, xi_err = self.camber(t, x, y[4])
        d = rhs(self.plant, x, heave=self.plant["z_delta"] * delta, pitch=self.plant["m_delta"] * delta)
        return [d[0], d[1], d[2], d[3], xi_err]


def main():
    model = json.load(open(sys.argv[1]))
    ours_z = np.array([float(r["z_m"]) for r in csv.DictReader(open(sys.argv[2]))])
    ours_seconds = float(sys.argv[3])
    loop = Loop(model)
    t_end, dt = model["duration_s"], model["sample_s"]
    t_eval = np.array([min(k * dt, t_end) for k in range(int(round(t_end / dt)) + 1)])
    y0 = [model["command"]["initial_depth"], 0.0, 0.0, 0.0, 0.0]
    results = []

    from scipy.integrate import solve_ivp

    t0 = time.perf_counter()
    sol = solve_ivp(loop.f, (0.0, t_end), y0, method="RK45", rtol=1e-8, atol=1e-10, t_eval=t_eval)
    scipy_s = time.perf_counter() - t0
    results.append(("SciPy solve_ivp RK45 (rtol 1e-8, atol 1e-10)", scipy_s, np.max(np.abs(sol.y[0] - ours_z)), sol.nfev))

    import control

    sys_nl = control.nlsys(lambda t, x, u, params: loop.f(t, x), None, inputs=0, states=5, outputs=5, name="fig3")
    t0 = time.perf_counter()
    resp = control.input_output_response(sys_nl, t_eval, 0, X0=y0)
    ctrl_s = time.perf_counter() - t0
    results.append(("python-control input_output_response (defaults)", ctrl_s, np.max(np.abs(resp.states[0] - ours_z)), None))
    t0 = time.perf_counter()
    resp_tight = control.input_output_response(sys_nl, t_eval, 0, X0=y0, solve_ivp_kwargs={"rtol": 1e-8, "atol": 1e-10})
    ctrl_tight_s = time.perf_counter() - t0
    results.append(("python-control input_output_response (rtol 1e-8)", ctrl_tight_s, np.max(np.abs(resp_tight.states[0] - ours_z)), None))

    print(f"| implementation | wall time per run | ratio to diveplane | max abs z difference to diveplane |")
    print(f"|---|---|---|---|")
    print(f"| diveplane Dormand-Prince 5(4) (rtol 1e-8, atol 1e-10) | {ours_seconds * 1e3:.2f} ms | 1 | 0 |")
    for name, secs, diff, _ in results:
        print(f"| {name} | {secs * 1e3:.0f} ms | {secs / ours_seconds:.0f}x | {diff:.2e} m |")
    agree = results[0][2] < 1e-6 and results[2][2] < 1e-6
    print()
    print("agreement (SciPy and tight python-control within 1e-6 m of diveplane):", "yes" if agree else "NO")
    if results[1][2] >= 1e-6:
        print(f"note: python-control at its default tolerances (rtol 1e-3) differs by {results[1][2]:.2e} m")
    sys.exit(0 if agree else 1)


if __name__ == "__main__":
    main()
