"""analyze() against ``diveplane analyze --json``, and its python-control export."""

import json
import subprocess
try:
    import tomllib
except ImportError:  # Python < 3.11: the same parser as a package
    import tomli as tomllib

import numpy as np
import pytest

import diveplane


@pytest.mark.parametrize("vehicle", ["vehicles/paper.toml", "vehicles/physical.toml"])
def test_analyze_equals_cli(repo, cli, vehicle):
    out = subprocess.run([str(cli), "analyze", str(repo / vehicle), "--json"], check=True, capture_output=True)
    expected = json.loads(out.stdout)
    a = diveplane.analyze(repo / vehicle)
    np.testing.assert_array_equal(a.A, np.array(expected["a"]))
    np.testing.assert_array_equal(a.b, np.array(expected["b"]))
    np.testing.assert_array_equal(a.poles, [complex(*p) for p in expected["poles"]])
    np.testing.assert_array_equal(a.zeros, [complex(*z) for z in expected["zeros"]])
    # The physical vehicle is minimum phase: no mu1, mu2 or C~ (null in the JSON, NaN here).
    nan = lambda v: float("nan") if v is None else v  # noqa: E731
    np.testing.assert_array_equal([a.mu1, a.mu2, a.k_p], [nan(expected["mu1"]), nan(expected["mu2"]), expected["k_p"]])
    np.testing.assert_array_equal(a.c_tilde, [nan(expected["c_tilde"][k]) for k in expected["state_order"]])
    assert a.state_order == ("z", "w", "q", "theta")


def test_statespace_zeros_reproduce_mu1_and_mu2(repo):
    control = pytest.importorskip("control")
    a = diveplane.analyze(repo / "vehicles/paper.toml")
    ss = a.to_statespace()
    assert isinstance(ss, control.StateSpace)
    zeros = np.sort_complex(control.zeros(ss))
    np.testing.assert_allclose(zeros.real, [-a.mu2, a.mu1], rtol=1e-9)
    np.testing.assert_allclose(zeros.imag, 0.0, atol=1e-9)
    np.testing.assert_allclose(np.sort_complex(control.poles(ss)), np.sort_complex(a.poles), atol=1e-9)
    # H(s) = k_p (s - mu1)(s + mu2) / d_p(s): the high-frequency gain is C A b.
    np.testing.assert_allclose((ss.C @ ss.A @ ss.B).item(), a.k_p, rtol=1e-12)
    # The output z_a = C~ x of Eq. (43) keeps only the stable zero.
    za = control.zeros(a.to_statespace("z_a"))
    np.testing.assert_allclose(np.real(za), [-a.mu2], rtol=1e-9)
    assert ss.input_labels == ["delta"] and ss.state_labels == ["z", "w", "q", "theta"]


def test_analyze_a_dict_equals_the_file(repo):
    path = repo / "vehicles/physical.toml"
    d = tomllib.loads(path.read_text())
    from_dict = diveplane.analyze(d, base_dir=path.parent)
    from_file = diveplane.analyze(path)
    np.testing.assert_array_equal(from_dict.A, from_file.A)
    np.testing.assert_array_equal(from_dict.zeros, from_file.zeros)
    d["hydrodynamics"]["z_w"]["value"] *= 1.1
    changed = diveplane.analyze(d, base_dir=path.parent)
    assert changed.A[1, 1] != from_file.A[1, 1] and not np.array_equal(changed.poles, from_file.poles)
