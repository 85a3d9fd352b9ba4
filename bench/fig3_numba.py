"""Baseline 2: the same closed-form right-hand side (fig3_analytic.py) compiled with numba
@njit, integrated by a jitted Dormand-Prince 5(4) loop with SciPy's RK45 step-size controller
and starting-step rule, sampled on the 0.01 s grid by the RK45 quartic dense output. The whole
run is one jitted call. Two loops: the 9-state one (command generator integrated with the
plant, as diveplane does) and the 5-state one (y_r in closed form). The 9-state loop has a
second, full-output variant: at every grid point it also evaluates the law (fig3_analytic.law_r)
at the interpolated state and stores z, delta, S and b*, as diveplane's timeseries does.

Usage: fig3_numba.py MODEL_JSON DIVEPLANE_CSV [REPEAT] [REF_CACHE]
"""
import importlib.util
import os
import time

import numpy as np
from numba import njit

import fig3_common as common

# A private copy of fig3_analytic, its functions replaced by jitted dispatchers (so the
# CPython baseline that imports fig3_analytic keeps the interpreted ones).
_spec = importlib.util.spec_from_file_location("fig3_analytic_numba",
                                               os.path.join(common.HERE, "fig3_analytic.py"))
J = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(J)
# inline='always' inlines at numba-IR level, which removes the by-value copies of the
# parameter tuples at every call (about 1.6x faster than plain @njit here).
for _name in J.JIT_FUNCTIONS:
    setattr(J, _name, njit(getattr(J, _name), inline="always"))
loop_rhs5 = J.loop_rhs
loop_rhs9 = J.loop_rhs9
law_r = J.law_r

# Dormand-Prince 5(4), as in scipy.integrate.RK45 (C, A, B, E and the dense-output P).
C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1])
AM = np.array([
    [0, 0, 0, 0, 0],
    [1 / 5, 0, 0, 0, 0],
    [3 / 40, 9 / 40, 0, 0, 0],
    [44 / 45, -56 / 15, 32 / 9, 0, 0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]])
B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
E = np.array([-71 / 57600, 0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
PD = np.array([
    [1, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0, 0, 0, 0],
    [0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
    [0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]])


@njit
def f_into5(t, y, out, pp, sp, pn, sn, c):
    r = loop_rhs5(t, y[0], y[1], y[2], y[3], y[4], pp, sp, pn, sn, c)
    for i in range(5):
        out[i] = r[i]


@njit
def f_into9(t, y, out, pp, sp, pn, sn, c):
    r = loop_rhs9(t, y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8], pp, sp, pn, sn, c)
    for i in range(9):
        out[i] = r[i]


@njit
def sample9(y, out, k, pn, sn, c):
    """Row k of the full output: z and the law's (delta, S, b*) at the 9-state y (the fig3
    actuator is ideal, so the applied camber is the law's)."""
    delta, _, s, b_star = law_r(y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8], pn, sn, c)
    out[k, 0] = y[0]
    out[k, 1] = delta
    out[k, 2] = s
    out[k, 3] = b_star


N_FULL = 4  # columns of the full output: z, delta, S, b*


def make_dopri(f_into, N, full=False):
    """The jitted Dormand-Prince loop for an N-state right-hand side f_into (both compile-time
    constants of the closure). full=True: the output rows are (z, delta, S, b*) from sample9 at
    the interpolated state (9 states only) instead of the interpolated state."""

    @njit
    def rms_scaled(v, scale):
        acc = 0.0
        for i in range(N):
            acc += (v[i] / scale[i]) ** 2
        return np.sqrt(acc / N)

    @njit
    def dopri(t_out, y0, rtol, atol, pp, sp, pn, sn, c):
        """Integrates to t_out[-1]; returns (states at t_out (n, N), rhs evaluations, accepted, rejected)."""
        n_out = t_out.shape[0]
        out = np.empty((n_out, N_FULL if full else N))
        yk = np.empty(N)
        t_end = t_out[-1]
        y = y0.copy()
        K = np.empty((7, N))
        Q = np.empty((N, 4))
        ys = np.empty(N)
        y_new = np.empty(N)
        scale = np.empty(N)
        err = np.empty(N)
        f_into(0.0, y, K[0], pp, sp, pn, sn, c)
        nfev = 1
        # scipy.integrate._ivp.common.select_initial_step, order 4
        for i in range(N):
            scale[i] = atol + abs(y[i]) * rtol
        d0 = rms_scaled(y, scale)
        d1 = rms_scaled(K[0], scale)
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, t_end)
        for i in range(N):
            ys[i] = y[i] + h0 * K[0, i]
        f_into(h0, ys, K[1], pp, sp, pn, sn, c)
        nfev += 1
        for i in range(N):
            err[i] = K[1, i] - K[0, i]
        d2 = rms_scaled(err, scale) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** 0.2
        h_abs = min(100 * h0, h1, t_end)
        t = 0.0
        k_out = 0
        accepted = 0
        rejected = 0
        while t < t_end:
            min_step = 10 * abs(np.nextafter(t, np.inf) - t)
            h_abs = max(h_abs, min_step)
            step_rejected = False
            while True:
                if h_abs < min_step:
                    raise RuntimeError("step size too small")
                t_new = t + h_abs
                if t_new > t_end:
                    t_new = t_end
                h = t_new - t
                h_abs = h
                for s in range(1, 6):
                    for i in range(N):
                        acc = 0.0
                        for j in range(s):
                            acc += AM[s, j] * K[j, i]
                        ys[i] = y[i] + h * acc
                    f_into(t + C[s] * h, ys, K[s], pp, sp, pn, sn, c)
                for i in range(N):
                    acc = 0.0
                    for j in range(6):
                        acc += B[j] * K[j, i]
                    y_new[i] = y[i] + h * acc
                f_into(t_new, y_new, K[6], pp, sp, pn, sn, c)
                nfev += 6
                for i in range(N):
                    acc = 0.0
                    for j in range(7):
                        acc += E[j] * K[j, i]
                    err[i] = acc * h
                    scale[i] = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                en = rms_scaled(err, scale)
                if en < 1.0:
                    factor = 10.0 if en == 0.0 else min(10.0, 0.9 * en ** -0.2)
                    if step_rejected:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    accepted += 1
                    break
                h_abs *= max(0.2, 0.9 * en ** -0.2)
                step_rejected = True
                rejected += 1
            # dense output on (t, t_new]: y(t + x h) = y + h sum_j (K^T P)_j x^(j+1)
            if k_out < n_out and t_out[k_out] <= t_new:
                for i in range(N):
                    for j in range(4):
                        acc = 0.0
                        for s in range(7):
                            acc += K[s, i] * PD[s, j]
                        Q[i, j] = acc
            while k_out < n_out and t_out[k_out] <= t_new:
                x = (t_out[k_out] - t) / h
                if full:
                    for i in range(N):
                        yk[i] = y[i] + h * (x * (Q[i, 0] + x * (Q[i, 1] + x * (Q[i, 2] + x * Q[i, 3]))))
                    sample9(yk, out, k_out, pn, sn, c)
                else:
                    for i in range(N):
                        out[k_out, i] = y[i] + h * (x * (Q[i, 0] + x * (Q[i, 1] + x * (Q[i, 2] + x * Q[i, 3]))))
                k_out += 1
            t = t_new
            for i in range(N):
                y[i] = y_new[i]
            for i in range(N):
                K[0, i] = K[6, i]
        return out, nfev, accepted, rejected

    return dopri


DOPRI = {5: make_dopri(f_into5, 5), 9: make_dopri(f_into9, 9), "9_full": make_dopri(f_into9, 9, full=True)}

OUTPUT_LABEL = {False: "z only", True: "z, delta, S, b* per sample"}


class NumbaDopri:
    """One jitted Dormand-Prince 5(4) run per run(); run() returns z on the grid, and for the
    full-output variant self.outputs holds (delta, S, b*) (3 x samples) of the last run."""

    def __init__(self, model, states=9, rtol=1e-8, atol=1e-10, full=False):
        self.full = full
        self.key = f"numba_dopri_{states}" + ("_full" if full else "")
        self.name = (f"numba @njit RHS + jitted Dormand-Prince 5(4) loop (SciPy controller), "
                     f"{common.form_label(states)}, {OUTPUT_LABEL[full]}")
        self.dopri = DOPRI["9_full" if full else states]
        self.args = (common.grid(model), common.initial_state(model, states), rtol, atol, *J.pack(model))
        t0 = time.perf_counter()
        self.run()  # compiles
        self.compile_s = time.perf_counter() - t0

    def run(self):
        out, self.nfev, self.steps, self.rejected = self.dopri(*self.args)
        if self.full:
            self.outputs = out[:, 1:].T
        return out[:, 0]

    def work(self):
        return f"{self.nfev} RHS / {self.steps} steps (+{self.rejected} rejected)"


def make(model):
    return [NumbaDopri(model, s) for s in common.STATES] + [NumbaDopri(model, 9, full=True)]


if __name__ == "__main__":
    common.standalone(make)
