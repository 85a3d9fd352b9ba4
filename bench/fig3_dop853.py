"""DOP853 baselines (8th order, 7th-order dense output) on the 9-state fig3_nominal loop, rtol
1e-8, atol 1e-10, sampled on the 0.01 s grid:
  - SciPy solve_ivp(method="DOP853") calling the plain-float RHS of fig3_analytic.py, and
  - the numba @njit RHS of fig3_numba.py inside a jitted loop that copies scipy.integrate.DOP853:
    its coefficients (imported from scipy.integrate._ivp.dop853_coefficients at run time), its
    starting-step rule (order 7), its step controller (error norm from the 5th- and 3rd-order
    estimates, exponent -1/8, safety 0.9, factors 0.2..10, no maximum step) and its dense
    output (3 extra stages in a step that holds a grid point, 7th-order interpolant). Two
    variants: z only, and z, delta, S, b* per sample (the law at the interpolated state).

Usage: fig3_dop853.py MODEL_JSON DIVEPLANE_CSV [REPEAT] [REF_CACHE]
"""
import time

import numpy as np
from numba import njit
from scipy.integrate import DOP853, solve_ivp
from scipy.integrate._ivp import dop853_coefficients as DC

import fig3_common as common
import fig3_numba as fnb

NS = DC.N_STAGES  # 12 stages; K has NS + 1 rows (the last is f(t_new, y_new)), NSE with the dense-output stages
NSE = DC.N_STAGES_EXTENDED
A = np.ascontiguousarray(DC.A)  # (16, 16): the step's tableau and the 3 extra stages
B = np.ascontiguousarray(DC.B)
CC = np.ascontiguousarray(DC.C)
E3 = np.ascontiguousarray(DC.E3)
E5 = np.ascontiguousarray(DC.E5)
D = np.ascontiguousarray(DC.D)  # (4, 16)
EXPONENT = -1.0 / 8.0  # -1 / (error_estimator_order + 1)


def make_dop853(f_into, N, full=False):
    """The jitted DOP853 loop for an N-state right-hand side f_into; full=True (9 states): the
    output rows are fig3_numba.sample9's (z, delta, S, b*) at the interpolated state."""
    sample9 = fnb.sample9
    n_cols = fnb.N_FULL if full else N

    @njit
    def rms_scaled(v, scale):
        acc = 0.0
        for i in range(N):
            acc += (v[i] / scale[i]) ** 2
        return np.sqrt(acc / N)

    @njit
    def dop853(t_out, y0, rtol, atol, pp, sp, pn, sn, c):
        """Integrates to t_out[-1]; returns (outputs at t_out, rhs evaluations, accepted, rejected)."""
        n_out = t_out.shape[0]
        out = np.empty((n_out, n_cols))
        t_end = t_out[-1]
        y = y0.copy()
        K = np.empty((NSE, N))
        F = np.empty((7, N))
        ys = np.empty(N)
        yk = np.empty(N)
        y_new = np.empty(N)
        scale = np.empty(N)
        err = np.empty(N)
        f_into(0.0, y, K[0], pp, sp, pn, sn, c)
        nfev = 1
        # scipy.integrate._ivp.common.select_initial_step, order 7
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
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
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
                # rk_step: stages 1..11, y_new from B, K[12] = f(t_new, y_new)
                for s in range(1, NS):
                    for i in range(N):
                        acc = 0.0
                        for j in range(s):
                            acc += A[s, j] * K[j, i]
                        ys[i] = y[i] + h * acc
                    f_into(t + CC[s] * h, ys, K[s], pp, sp, pn, sn, c)
                for i in range(N):
                    acc = 0.0
                    for j in range(NS):
                        acc += B[j] * K[j, i]
                    y_new[i] = y[i] + h * acc
                f_into(t_new, y_new, K[NS], pp, sp, pn, sn, c)
                nfev += NS
                # DOP853._estimate_error_norm
                e5 = 0.0
                e3 = 0.0
                for i in range(N):
                    sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                    a5 = 0.0
                    a3 = 0.0
                    for j in range(NS + 1):
                        a5 += E5[j] * K[j, i]
                        a3 += E3[j] * K[j, i]
                    e5 += (a5 / sc) ** 2
                    e3 += (a3 / sc) ** 2
                if e5 == 0.0 and e3 == 0.0:
                    en = 0.0
                else:
                    en = h * e5 / np.sqrt((e5 + 0.01 * e3) * N)
                if en < 1.0:
                    factor = 10.0 if en == 0.0 else min(10.0, 0.9 * en ** EXPONENT)
                    if step_rejected:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    accepted += 1
                    break
                h_abs *= max(0.2, 0.9 * en ** EXPONENT)
                step_rejected = True
                rejected += 1
            # DOP853._dense_output_impl, only for a step that holds a grid point (as solve_ivp)
            if k_out < n_out and t_out[k_out] <= t_new:
                for s in range(NS + 1, NSE):
                    for i in range(N):
                        acc = 0.0
                        for j in range(s):
                            acc += A[s, j] * K[j, i]
                        ys[i] = y[i] + h * acc
                    f_into(t + CC[s] * h, ys, K[s], pp, sp, pn, sn, c)
                nfev += NSE - NS - 1
                for i in range(N):
                    dy = y_new[i] - y[i]
                    F[0, i] = dy
                    F[1, i] = h * K[0, i] - dy
                    F[2, i] = 2 * dy - h * (K[NS, i] + K[0, i])
                    for r in range(4):
                        acc = 0.0
                        for j in range(NSE):
                            acc += D[r, j] * K[j, i]
                        F[3 + r, i] = h * acc
            while k_out < n_out and t_out[k_out] <= t_new:
                x = (t_out[k_out] - t) / h
                x1 = 1.0 - x
                # Dop853DenseOutput: Horner over reversed(F), alternating factors x and 1 - x
                for i in range(N):
                    acc = 0.0
                    for r in range(6, -1, -1):
                        acc += F[r, i]
                        acc *= x if r % 2 == 0 else x1
                    yk[i] = y[i] + acc
                if full:
                    sample9(yk, out, k_out, pn, sn, c)
                else:
                    for i in range(N):
                        out[k_out, i] = yk[i]
                k_out += 1
            t = t_new
            for i in range(N):
                y[i] = y_new[i]
            for i in range(N):
                K[0, i] = K[NS, i]
        return out, nfev, accepted, rejected

    return dop853


DOP853_LOOPS = {False: make_dop853(fnb.f_into9, 9), True: make_dop853(fnb.f_into9, 9, full=True)}


class NumbaDop853:
    """One jitted DOP853 run per run(); run() returns z on the grid, and for the full-output
    variant self.outputs holds (delta, S, b*) (3 x samples) of the last run."""

    def __init__(self, model, rtol=1e-8, atol=1e-10, full=False):
        self.full = full
        self.key = "numba_dop853_9" + ("_full" if full else "")
        self.name = (f"numba @njit RHS + jitted DOP853 loop (SciPy DOP853 controller and dense output), "
                     f"{common.form_label(9)}, {fnb.OUTPUT_LABEL[full]}")
        self.loop = DOP853_LOOPS[full]
        self.args = (common.grid(model), common.initial_state(model, 9), rtol, atol, *fnb.J.pack(model))
        t0 = time.perf_counter()
        self.run()  # compiles
        self.compile_s = time.perf_counter() - t0

    def run(self):
        out, self.nfev, self.steps, self.rejected = self.loop(*self.args)
        if self.full:
            self.outputs = out[:, 1:].T
        return out[:, 0]

    def work(self):
        return f"{self.nfev} RHS / {self.steps} steps (+{self.rejected} rejected)"


class SciPyDOP853:
    """SciPy solve_ivp DOP853 with t_eval on the grid, the plain-float analytic RHS."""

    def __init__(self, model, rtol=1e-8, atol=1e-10):
        self.key = "scipy_dop853_9"
        self.name = f"SciPy solve_ivp DOP853, analytic Lie derivatives (plain-float RHS), {common.form_label(9)}"
        t0 = time.perf_counter()
        self.fun = common.scipy_fun(model, 9)
        self.t = common.grid(model)
        self.y0 = common.initial_state(model, 9)
        self.rtol, self.atol = rtol, atol
        self.compile_s = time.perf_counter() - t0
        self.nfev = None
        self._steps = None

    def run(self):
        sol = solve_ivp(self.fun, (0.0, self.t[-1]), self.y0, method="DOP853", rtol=self.rtol, atol=self.atol,
                        t_eval=self.t)
        if not sol.success:
            raise RuntimeError(sol.message)
        self.nfev = sol.nfev
        return sol.y[0]

    def count_steps(self):
        """(accepted, rejected, RHS without dense output) from an untimed run of the same DOP853
        stepper (solve_ivp does not report steps): 2 evaluations to start, 12 per attempted step;
        solve_ivp adds 3 per step that holds a grid point for the dense output."""
        if self._steps is None:
            s = DOP853(self.fun, 0.0, self.y0, self.t[-1], rtol=self.rtol, atol=self.atol)
            accepted = 0
            while s.status == "running":
                s.step()
                accepted += 1
            if s.status != "finished":
                raise RuntimeError("DOP853 failed")
            self._steps = (accepted, (s.nfev - 2) // 12 - accepted, s.nfev)
        return self._steps

    def work(self):
        acc, rej, _ = self.count_steps()
        return f"{self.nfev} RHS / {acc} steps (+{rej} rejected)"


def make(model):
    return [SciPyDOP853(model), NumbaDop853(model), NumbaDop853(model, full=True)]


if __name__ == "__main__":
    common.standalone(make)
