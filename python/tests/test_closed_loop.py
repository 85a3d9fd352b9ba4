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
