"""``diveplane analyze SCENARIO --closed-loop``: its margins and sensitivity peak against
python-control's ``stability_margins`` on the same loop L(s), read from the CLI's JSON."""

import json
import subprocess

import numpy as np
import pytest

control = pytest.importorskip("control")

LAWS = ["pid", "lqi", "cascaded_pid"]


def closed_loop(cli, repo, law):
    out = subprocess.run(
        [str(cli), "analyze", str(repo / "scenarios" / "comparison" / f"{law}.toml"), "--closed-loop", "--json"],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)


def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


@pytest.mark.parametrize("law", LAWS)
def test_margins_match_python_control(cli, repo, law):
    v = closed_loop(cli, repo, law)
    loop, m = v["loop"], v["margins"]
    a = np.array(loop["a"])
    sys = control.ss(a, np.array(loop["b"]).reshape(-1, 1), np.array(loop["c"]).reshape(1, -1), [[loop["d"]]])
    gm, pm, sm, wpc, wgc, wms = control.stability_margins(sys)
    assert m["closed_loop_stable"]
    assert rel(m["gain_margin"], gm) < 1e-6, (m, gm)
    assert rel(m["phase_crossover_rad_s"], wpc) < 1e-6, (m, wpc)
    assert rel(m["phase_margin_deg"], pm) < 1e-6, (m, pm)
    assert rel(m["gain_crossover_rad_s"], wgc) < 1e-6, (m, wgc)
    # control.margin is the same pair of margins.
    gm2, pm2, _, _ = control.margin(sys)
    assert rel(m["gain_margin"], gm2) < 1e-6 and rel(m["phase_margin_deg"], pm2) < 1e-6
    # Ms against the peak of |1/(1 + L)| of python-control's L(jw) on a fine grid around
    # the reported peak: as high as any grid point, and within 1e-6 of the highest.
    if m["sensitivity_peak_rad_s"] is None:
        # The supremum is |S(j inf)| = 1 (D = 0): |S| stays below it everywhere.
        assert m["sensitivity_peak"] == 1.0
        w = np.logspace(-4, 4, 20001)
        assert np.abs(1.0 / (1.0 + np.asarray(sys(1j * w)).ravel())).max() <= 1.0 + 1e-9
        return
    w = m["sensitivity_peak_rad_s"] * np.logspace(-0.5, 0.5, 20001)
    s = np.abs(1.0 / (1.0 + np.asarray(sys(1j * w)).ravel()))
    assert m["sensitivity_peak"] >= s.max() * (1 - 1e-12)
    assert rel(m["sensitivity_peak"], s.max()) < 1e-6, (m["sensitivity_peak"], s.max())


def test_a_law_without_a_linear_form_is_refused_by_name(cli, repo):
    out = subprocess.run(
        [str(cli), "analyze", str(repo / "scenarios" / "paper" / "fig3_nominal.toml"), "--closed-loop"],
        capture_output=True,
        text=True,
    )
    assert out.returncode != 0
    assert "the depth law `dorsal_only` has no linear form" in out.stderr


@pytest.mark.parametrize("law", LAWS)
def test_python_closed_loop_is_the_clis_and_python_controls(cli, repo, law):
    """``diveplane.closed_loop`` gives the CLI's loop and margins, bit for bit, and its
    ``to_statespace()`` gives python-control the same margins."""
    import diveplane

    path = repo / "scenarios" / "comparison" / f"{law}.toml"
    la = diveplane.closed_loop(path)
    v = closed_loop(cli, repo, law)
    assert la.law == v["loop"]["law"] and list(la.states) == v["loop"]["states"]
    assert np.array_equal(la.A, np.array(v["loop"]["a"])) and np.array_equal(la.C.ravel(), v["loop"]["c"])
    for k, x in v["margins"].items():
        if x is None:
            assert not np.isfinite(la.margins[k]), k
        else:
            assert la.margins[k] == x, k
    assert np.array_equal(la.magnitude_db, [p["magnitude_db"] for p in v["bode"]])
    gm, pm, _, _ = control.margin(la.to_statespace())
    assert rel(la.margins["gain_margin"], gm) < 1e-6 and rel(la.margins["phase_margin_deg"], pm) < 1e-6


def test_python_bode_plot_draws_the_loop(repo, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import diveplane

    la = diveplane.closed_loop(repo / "scenarios" / "comparison" / "pid.toml", w_min=0.01, w_max=100.0, count=5)
    assert la.w_rad_s[0] == pytest.approx(0.01) and la.w_rad_s[-1] == pytest.approx(100.0) and len(la.w_rad_s) == 5
    cplt = la.bode_plot()
    fig = cplt.figure
    # Magnitude and phase axes, and the loop's crossovers within the plotted range.
    assert len(fig.axes) >= 2
    fig.savefig(tmp_path / "bode.png")
    assert (tmp_path / "bode.png").stat().st_size > 10_000


def test_python_closed_loop_refuses_a_nonlinear_law_and_a_bad_grid(repo):
    import diveplane

    with pytest.raises(diveplane.DiveplaneError, match="the depth law `dorsal_only` has no linear form"):
        diveplane.closed_loop(repo / "scenarios" / "paper" / "fig3_nominal.toml")
    with pytest.raises(diveplane.DiveplaneError, match="w_min"):
        diveplane.closed_loop(repo / "scenarios" / "comparison" / "pid.toml", w_min=10.0, w_max=1.0)
