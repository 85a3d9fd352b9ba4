"""Shared pieces of the fig3_nominal baselines: model loading, the output grid, the
diveplane timeseries, the DOP853 reference, accuracy checks, timing, and a self-test of
the hand-derived Lie derivatives (python fig3_common.py selftest MODEL_JSON)."""
import csv
import json
import math
import os
import statistics
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fig3_analytic as A  # noqa: E402


def load_model(path):
    with open(path) as fh:
        model = json.load(fh)
    if model.get("has_waves"):
        raise SystemExit("the baselines model the wave-free loop only")
    return model


def grid(model):
    """Sample times k * dt, k = 0..n (as diveplane computes them, never accumulated)."""
    t_end, dt = model["duration_s"], model["sample_s"]
    n = int(round(t_end / dt))
    return np.array([min(k * dt, t_end) for k in range(n + 1)])


STATES = (9, 5)  # the 9-state loop (command generator integrated, as diveplane) and the 5-state one


def initial_state(model, states=9):
    """At rest at the initial depth: (z, w, q, theta, int) = (z0, 0, 0, 0, 0) and, for 9 states,
    the command generator (y_r, y_r', y_r'', y_r''') = (z0, 0, 0, 0)."""
    z0 = model["command"]["initial_depth"]
    return np.array([z0, 0.0, 0.0, 0.0, 0.0] + ([z0, 0.0, 0.0, 0.0] if states == 9 else []))


def form_label(states):
    return "9 states, y_r integrated" if states == 9 else "5 states, closed-form y_r"


def read_diveplane(path):
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    return np.array([float(r["t_s"]) for r in rows]), np.array([float(r["z_m"]) for r in rows])


def scipy_fun(model, states=9):
    """The analytic loop right-hand side (9- or 5-state form) as a SciPy-style f(t, y)."""
    pp, sp, pn, sn, c = A.pack(model)
    if states == 9:
        rhs9 = A.loop_rhs9

        def fun(t, y):
            z, w, q, th, i, y0, y1, y2, y3 = y.tolist()
            return rhs9(t, z, w, q, th, i, y0, y1, y2, y3, pp, sp, pn, sn, c)

        return fun
    rhs = A.loop_rhs

    def fun(t, y):
        z, w, q, th, i = y.tolist()
        return rhs(t, z, w, q, th, i, pp, sp, pn, sn, c)

    return fun


def _states_cache(cache):
    return None if cache is None else os.path.splitext(cache)[0] + "_states.npy"


def reference_states(model, cache=None, states=9):
    """The state (states x samples) on the grid from SciPy DOP853 at rtol 1e-11, atol 1e-13
    (analytic RHS), on the 9-state form unless told otherwise; cached (the caches hold the
    9-state reference only: z in `cache`, the whole state beside it in *_states.npy)."""
    cache = cache if states == 9 else None
    full = _states_cache(cache)
    if full and os.path.exists(full) and os.path.exists(cache):
        return np.load(full)
    from scipy.integrate import solve_ivp

    t = grid(model)
    sol = solve_ivp(scipy_fun(model, states), (0.0, t[-1]), initial_state(model, states), method="DOP853",
                    rtol=1e-11, atol=1e-13, t_eval=t)
    if not sol.success:
        raise SystemExit(f"DOP853 reference failed: {sol.message}")
    if cache:
        os.makedirs(os.path.dirname(cache) or ".", exist_ok=True)
        np.save(cache, sol.y[0])
        np.save(full, sol.y)
    return sol.y


def reference_z(model, cache=None, states=9):
    """z on the grid of the DOP853 reference (see reference_states)."""
    if states == 9 and cache and os.path.exists(cache) and os.path.exists(_states_cache(cache)):
        return np.load(cache)
    return reference_states(model, cache, states)[0]


# The per-sample law outputs the full-output rows return, beside z, and the diveplane
# timeseries.csv column of each.
LAW_OUTPUTS = (("delta", "delta_m"), ("S", "s_sliding"), ("b*", "b_star_m_s3_per_m"))


# A full-output row's delta, S and b* must lie within OUTPUT_RTOL * max |column| of both
# diveplane's column and the law at the reference state. The Eq. (56) law is high-gain (k1 S,
# lambda0 = 20), so at rtol 1e-8 diveplane's own delta differs from the law at the reference
# state by about 4e-6 of max |delta| and its S by about 1.5e-5 of max |S|.
OUTPUT_RTOL = 1e-4


def law_outputs(model, x):
    """(delta, S, b*) (3 x samples) of the Eq. (56) law evaluated, in CPython, at the 9-state
    samples x (9 x samples), as diveplane evaluates it at each output sample."""
    pp, sp, pn, sn, c = A.pack(model)
    out = np.empty((3, x.shape[1]))
    for k in range(x.shape[1]):
        d, _, s, b = A.law_r(*x[:, k].tolist(), pn, sn, c)
        out[:, k] = (d, s, b)
    return out


_REF_OUTPUTS = {}


def reference_law_outputs(model, cache=None):
    """(delta, S, b*) of the law at the DOP853 reference state (memoised per cache file)."""
    if cache is None or cache not in _REF_OUTPUTS:
        out = law_outputs(model, reference_states(model, cache))
        if cache is None:
            return out
        _REF_OUTPUTS[cache] = out
    return _REF_OUTPUTS[cache]


def read_columns(path, names):
    """The named columns of a diveplane timeseries CSV (a dict name -> array)."""
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    return {n: np.array([float(r[n]) for r in rows]) for n in names}


def output_errors(outs, model, ours_csv, ref_cache=None):
    """For the law outputs outs = (delta, S, b*) (3 x samples): {name: (max abs difference from
    diveplane's CSV column, max abs difference from the law at the reference state, max abs of
    the reference column)}."""
    cols = read_columns(ours_csv, [c for _, c in LAW_OUTPUTS])
    ref = reference_law_outputs(model, ref_cache)
    res = {}
    for i, (name, col) in enumerate(LAW_OUTPUTS):
        res[name] = (float(np.max(np.abs(outs[i] - cols[col]))), float(np.max(np.abs(outs[i] - ref[i]))),
                     float(np.max(np.abs(ref[i]))))
    return res


def errors(z, model, ours_csv, ref_cache=None):
    t_ours, z_ours = read_diveplane(ours_csv)
    t = grid(model)
    if len(t_ours) != len(t) or np.max(np.abs(t_ours - t)) > 1e-12:
        raise SystemExit("diveplane CSV is not on the model's sample grid")
    z_ref = reference_z(model, ref_cache)
    return float(np.max(np.abs(z - z_ours))), float(np.max(np.abs(z - z_ref)))


def time_runs(run, repeat):
    """Wall time of each of `repeat` calls of run() (seconds)."""
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run()
        out.append(time.perf_counter() - t0)
    return out


def standalone(make, argv=None):
    """Command line of one baseline: MODEL_JSON DIVEPLANE_CSV [REPEAT] [REF_CACHE].
    make(model) returns a list of implementations (see run_all.py for the interface)."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2:
        raise SystemExit(f"usage: {sys.argv[0]} MODEL_JSON DIVEPLANE_CSV [REPEAT] [REF_CACHE]")
    model = load_model(argv[0])
    repeat = int(argv[2]) if len(argv) > 2 else 20
    cache = argv[3] if len(argv) > 3 else None
    ok = True
    for impl in make(model):
        z = impl.run()
        d_ours, d_ref = errors(z, model, argv[1], cache)
        ok &= d_ours < 1e-6
        times = time_runs(impl.run, repeat)
        print(f"{impl.name}")
        print(f"  max |z - z_diveplane| = {d_ours:.2e} m   max |z - z_ref(DOP853 1e-11)| = {d_ref:.2e} m")
        if getattr(impl, "outputs", None) is not None:
            for name, (d_o, d_r, scale) in output_errors(impl.outputs, model, argv[1], cache).items():
                good = max(d_o, d_r) <= OUTPUT_RTOL * scale
                ok &= good
                print(f"  {name}: max |diff| from diveplane {d_o:.2e}, from the law at z_ref's state {d_r:.2e} "
                      f"(max |{name}| {scale:.2e}; limit {OUTPUT_RTOL:.0e} of it) {'ok' if good else 'FAIL'}")
        print(f"  setup/compile {impl.compile_s:.3f} s (excluded);  {repeat} runs: median "
              f"{statistics.median(times) * 1e3:.3f} ms, min {min(times) * 1e3:.3f} ms;  work: {impl.work()}")
    sys.exit(0 if ok else 1)


def selftest(model):
    """Checks the closed-form crossflow and Lie terms against finite differences, a fine
    quadrature, and the nested dual numbers of fig3_pure_python_duals.py."""
    import fig3_pure_python_duals as duals

    pp, sp, pn, sn, c = A.pack(model)
    loop = duals.Loop(model)
    rng = np.random.default_rng(1)
    worst = {}

    def note(name, err):
        worst[name] = max(worst.get(name, 0.0), err)

    profiles = [sn, (-0.64, 0.0, -0.4, 0.06, 0.3, 0.1, 0.55, 0.08, 0.64, 0.0)]
    for _ in range(200):
        w, q = rng.normal(0.0, 0.3), rng.normal(0.0, 0.5)
        for S in profiles:
            # fine Simpson quadrature of the integrals themselves
            xs = np.linspace(S[0], S[-2], 200001)
            bx = np.interp(xs, S[0::2], S[1::2])
            u = w - xs * q
            wts = np.ones_like(xs)
            wts[1:-1:2], wts[2:-1:2] = 4.0, 2.0
            hq = (xs[1] - xs[0]) / 3.0
            F, G = A.crossflow(w, q, S)
            note("F vs Simpson", abs(F - hq * np.sum(wts * bx * u * np.abs(u))))
            note("G vs Simpson", abs(G - hq * np.sum(wts * xs * bx * u * np.abs(u))))
            # analytic first/second derivatives vs central differences
            s0, s1, s2, s3 = A.moments(w, q, S)
            h = 1e-6
            Fp, Gp = A.crossflow(w + h, q, S)
            Fm, Gm = A.crossflow(w - h, q, S)
            note("F_w", abs((Fp - Fm) / (2 * h) - 2 * (w * s0 - q * s1)))
            note("G_w", abs((Gp - Gm) / (2 * h) - 2 * (w * s1 - q * s2)))
            Fp, Gp = A.crossflow(w, q + h, S)
            Fm, Gm = A.crossflow(w, q - h, S)
            note("F_q", abs((Fp - Fm) / (2 * h) + 2 * (w * s1 - q * s2)))
            note("G_q", abs((Gp - Gm) / (2 * h) + 2 * (w * s2 - q * s3)))
            mp = A.moments(w + h, q, S)
            mm = A.moments(w - h, q, S)
            note("F_ww", abs((2 * (w + h) * mp[0] - 2 * q * mp[1] - 2 * (w - h) * mm[0] + 2 * q * mm[1]) / (2 * h)
                             - 2 * s0))
    for _ in range(200):
        x = [rng.normal(0, 1.0), rng.normal(0, 0.2), rng.normal(0, 0.3), rng.normal(0, 0.3)]
        xi1, xi2, xi3, a_s, b_s = A.lie(*x, pn, sn, c)
        # dual numbers (the same algorithm as diveplane's Rust)
        f = duals.rhs(loop.nominal, x)
        along_f = loop.xi3([duals.D(xi, fi) for xi, fi in zip(x, f)])
        along_b = loop.xi3([duals.D(xi, bi) for xi, bi in zip(x, loop.b)])
        scale = max(1.0, abs(a_s))
        note("xi2 vs duals", abs(xi2 - duals.dot(loop.c, f)))
        note("xi3 vs duals", abs(xi3 - along_f.re))
        note("a* vs duals (rel)", abs(a_s - along_f.eps) / scale)
        note("b* vs duals (rel)", abs(b_s - along_b.eps) / abs(along_b.eps))
        # finite differences of xi3 along f and b
        h = 1e-6
        fx = A.plant_rhs(x[1], x[2], x[3], 0.0, 0.0, pn, sn)
        for name, v, val in (("a* vs FD (rel)", fx, a_s), ("b* vs FD (rel)", c[4:8], b_s)):
            xp = [xi + h * vi for xi, vi in zip(x, v)]
            xm = [xi - h * vi for xi, vi in zip(x, v)]
            fd = (A.lie(*xp, pn, sn, c)[2] - A.lie(*xm, pn, sn, c)[2]) / (2 * h)
            note(name, abs(fd - val) / max(1.0, abs(val)))
    # the 9-state form: fed the closed-form reference, it gives the 5-state derivatives, and its
    # generator model's fourth derivative matches the closed form's (central differences)
    pp = A.pack(model)[0]
    spp = A.pack(model)[1]
    for _ in range(200):
        t = rng.uniform(0.01, 40.0)
        x = [rng.normal(0, 1.0), rng.normal(0, 0.2), rng.normal(0, 0.3), rng.normal(0, 0.3), rng.normal(0, 0.1)]
        r = A.reference(t, c)
        d5 = A.loop_rhs(t, *x, pp, spp, pn, sn, c)
        d9 = A.loop_rhs9(t, *x, *r, pp, spp, pn, sn, c)
        note("9 vs 5 states (rel)", max(abs(a - b) / max(1.0, abs(a)) for a, b in zip(d5, d9)))
        h = 1e-4
        fd = (A.reference(t + h, c)[3] - A.reference(t - h, c)[3]) / (2 * h)
        note("y_r'''' model vs FD", abs(d9[8] - fd) + max(abs(d9[5 + i] - r[i + 1]) for i in range(3)))
    ok = True
    for name, err in worst.items():
        limit = 1e-6 if ("FD" in name or name.startswith(("F_", "G_"))) else 1e-9
        flag = "ok" if err < limit else "FAIL"
        ok &= err < limit
        print(f"  {name:22s} max error {err:.2e}  (limit {limit:.0e}) {flag}")
    return ok


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "selftest":
        print("self-test of the closed-form crossflow and Lie derivatives:")
        sys.exit(0 if selftest(load_model(sys.argv[2])) else 1)
    raise SystemExit("usage: fig3_common.py selftest MODEL_JSON")
