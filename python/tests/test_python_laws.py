"""Laws written in Python in the scenario's closed loop (``diveplane.run(s, depth_law=...,
pitch_law=...)``): what they see, their own states, the governor designed on them, and the
errors: an exception stops the run with the law's name, the time and the traceback; a value
that is no finite float of the right shape is refused naming the law and the time."""

import math

import numpy as np
import pytest

import diveplane
from diveplane import DiveplaneError, SimulationError

FIG3 = "scenarios/paper/fig3_nominal.toml"
PITCH = "scenarios/combined/pitch_setpoint.toml"
LQI = "scenarios/comparison/lqi.toml"


class Pd:
    """delta = -(kz (z - y_r) + kw w + kq q + kt theta): state feedback on the physical
    vehicle (the gains of python/examples/lqr_law.py's LQR, rounded)."""

    name = "pd_py"

    def __init__(self, gains=(0.93, 0.22, -0.028, -1.03)):
        self.kz, self.kw, self.kq, self.kt = gains

    def command(self, inp):
        return -(self.kz * (inp.z - inp.y_r) + self.kw * inp.w + self.kq * inp.q + self.kt * inp.theta)


class Pid(Pd):
    """Pd plus an integral of the depth error, a state of the law's own."""

    name = "pid_py"
    aux_names = ("depth_error_integral_m_s",)
    initial_aux = (0.0,)

    def command(self, inp):
        e = inp.z - inp.y_r
        return Pd.command(self, inp) - 0.4 * inp.aux[0], (e,)


@pytest.fixture
def lqi(repo):
    return diveplane.load_scenario(repo / LQI)


def test_a_python_law_flies_the_scenarios_loop(lqi):
    r = diveplane.run(lqi, depth_law=Pid())
    rust = diveplane.run(lqi)
    # The same loop: the same grid and columns, the camber within the same 40 mm actuator.
    assert list(r.columns) == [c for c in rust.columns if c in diveplane.TIMESERIES_COLUMNS]
    np.testing.assert_array_equal(r.time, rust.time)
    assert np.all(np.abs(r["delta_mm"]) <= 40.0 + 1e-9)
    assert all(np.isfinite(v).all() for v in r.columns.values())
    # It dives to the target (the integral removes the offset) and differs from the Rust law.
    assert abs(r["z_m"][-1] - 1.0) < 0.02
    assert not np.array_equal(r["delta_mm"], rust["delta_mm"])


def test_the_input_carries_state_reference_aux_and_limits(repo, lqi):
    seen = []

    def law(inp):
        if not seen:
            seen.append(inp)
            assert isinstance(inp, diveplane.DepthInput)
            assert inp.x.dtype == np.float64 and inp.x.shape == (4,)
            assert inp.reference.shape == (4,) and inp.aux.shape == (0,)
            assert (inp.z, inp.w, inp.q, inp.theta) == tuple(inp.x)
            assert inp.y_r == inp.reference[0]
            assert inp.camber_max == pytest.approx(0.04)
            assert math.isfinite(inp.foil_force) and math.isfinite(inp.foil_mean_moment)
        return 0.0

    # Without the governor's probe runs (whose servo has no limit), the run's own calls.
    diveplane.run(lqi.with_({"command.governor": {"enabled": False, "margin": 0.9, "period_s": 0.2}}), depth_law=law)
    assert seen and seen[0].t == 0.0
    # A scenario without a camber limit gives inf.
    limits = []
    diveplane.run(diveplane.load_scenario(repo / FIG3).with_(simulation__duration_s=0.1), depth_law=lambda i: limits.append(i.camber_max) or 0.0)
    assert limits and all(v == math.inf for v in limits)


def test_runs_with_a_python_law_are_deterministic(lqi):
    a = diveplane.run(lqi, depth_law=Pid())
    b = diveplane.run(lqi, depth_law=Pid())
    assert a.timeseries_csv() == b.timeseries_csv()
    assert a.summary == b.summary


@pytest.fixture
def fig3(repo):
    # No camber limit, so no governor (whose probe runs would call the law first); the
    # vehicle holds still at zero camber.
    return diveplane.load_scenario(repo / FIG3)


def test_an_exception_stops_the_run_with_the_law_the_time_and_the_traceback(fig3):
    class Failing:
        name = "failing_law"

        def command(self, inp):
            if inp.t > 2.0:
                return 1.0 / 0.0
            return 0.0

    with pytest.raises(SimulationError) as info:
        diveplane.run(fig3, depth_law=Failing())
    e = info.value
    first = str(e).splitlines()[0]
    assert 'the Python depth law "failing_law" raised ZeroDivisionError: float division by zero at t = 2.00' in first
    assert first.startswith(str(fig3.path)) and first.endswith("; the run stopped there")
    assert "Traceback (most recent call last)" in str(e) and "return 1.0 / 0.0" in str(e)
    assert isinstance(e.__cause__, ZeroDivisionError)
    assert e.__cause__.__traceback__ is not None
    # The samples up to the stop.
    assert 1.99 <= e.partial["t_s"][-1] <= 2.0 + 1e-12
    assert list(e.partial) == [c for c in diveplane.run(fig3).columns if c in diveplane.TIMESERIES_COLUMNS]
    assert 2.0 < e.stopped_at_s < 2.01


def test_a_law_failing_in_the_governors_probe_run_says_so(lqi):
    def law(inp):
        raise ValueError("no")

    with pytest.raises(SimulationError, match=r"raised ValueError: no at t = 0\.000000 s of the reference governor's probe run"):
        diveplane.run(lqi, depth_law=law)


def test_keyboard_interrupt_in_a_law_is_raised_as_it_is(fig3):
    def law(inp):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        diveplane.run(fig3, depth_law=law)


@pytest.mark.parametrize(
    "value, problem",
    [
        ("0.1", r"returned a str as the camber; it must be a float \(m\)"),
        (None, r"returned None as the camber"),
        (True, r"returned a bool \(True\) as the camber"),
        (math.nan, r"returned the camber NaN; it must be a finite number"),
        (math.inf, r"returned the camber inf"),
        (np.array([0.01]), r"returned a ndarray of shape \(1,\) as the camber"),
        ((0.01, (0.0,)), r"returned a tuple as the camber"),
    ],
)
def test_a_bad_return_value_names_the_law_and_the_time(fig3, value, problem):
    def bad_law(inp):
        return value if inp.t >= 1.0 else 0.0

    with pytest.raises(DiveplaneError, match=r'fig3_nominal.toml: the Python depth law "bad_law" ' + problem + r".* at t = 1\.0\d* s$") as info:
        diveplane.run(fig3, depth_law=bad_law)
    assert not isinstance(info.value, SimulationError)
    assert "\n" not in str(info.value)


def test_numpy_scalars_and_ints_are_floats(lqi):
    short = lqi.with_(simulation__duration_s=1.0)
    for value in (np.float32(0.001), np.zeros(()) + 0.001, np.float64(0.001)):
        r = diveplane.run(short, depth_law=lambda inp: value)
        assert r["delta_mm"][-1] == pytest.approx(1.0, rel=1e-6)
    assert diveplane.run(short, depth_law=lambda inp: 0)["delta_mm"][-1] == 0.0


@pytest.mark.parametrize(
    "result, problem",
    [
        (0.0, r"returned a single number; a law with aux_names \[\"i\"\] returns \(delta, aux_rates\)"),
        ((0.0, (1.0, 2.0)), r"returned aux_rates 2 values; it must be 1 finite numbers"),
        ((0.0, (math.nan,)), r"returned aux_rates NaN at index 0"),
        ((0.0, "a"), r"returned aux_rates a str"),
    ],
)
def test_a_law_with_states_returns_their_rates(fig3, result, problem):
    class Law:
        aux_names = ("i",)

        def command(self, inp):
            return result

    with pytest.raises(DiveplaneError, match=r'Python depth law "Law" ' + problem + r".* at t = 0\.000000 s$"):
        diveplane.run(fig3, depth_law=Law())


def test_a_law_that_does_not_fit_is_refused_before_the_run(lqi):
    with pytest.raises(DiveplaneError, match=r"depth_law: a <class 'object'> has no command\(\) method and is not callable"):
        diveplane.run(lqi, depth_law=object())

    class Law:
        aux_names = "ab"

        def command(self, inp):
            return 0.0

    with pytest.raises(DiveplaneError, match=r'depth_law "Law": aux_names: must be a sequence of strings, got one string'):
        diveplane.run(lqi, depth_law=Law())
    Law.aux_names = ("a", "b")
    Law.initial_aux = (0.0,)
    with pytest.raises(DiveplaneError, match=r'depth_law "Law": initial_aux: must be 2 finite numbers, got 1 values'):
        diveplane.run(lqi, depth_law=Law())
    Law.aux_names = [f"s{i}" for i in range(9)]
    with pytest.raises(DiveplaneError, match=r"aux_names: 9 states; a Python law may have at most 8"):
        diveplane.run(lqi, depth_law=Law())
    Law.name = 3
    with pytest.raises(DiveplaneError, match=r"depth_law.name: must be a string"):
        diveplane.run(lqi, depth_law=Law())


def test_initial_aux_sets_the_laws_states(lqi):
    class Law:
        aux_names = ("a", "b")

        def initial_aux(self):
            return [1.0, -2.0]

        def command(self, inp):
            if inp.t == 0.0:
                assert list(inp.aux) == [1.0, -2.0]
            return 0.0, (0.0, 1.0)

    r = diveplane.run(lqi.with_(simulation__duration_s=1.0), depth_law=Law())
    assert len(r) == 101


def test_the_governor_is_designed_on_the_python_law(lqi):
    # The 40 mm camber limit calls for the reference governor, whose table is the law's own
    # camber response: its probe run calls the law before the run does.
    def runs(scenario):
        times = []
        diveplane.run(scenario, depth_law=lambda inp: times.append(inp.t) or -0.93 * (inp.z - inp.y_r))
        return times.count(0.0)

    alone = runs(lqi.with_({"command.governor": {"enabled": False, "margin": 0.9, "period_s": 0.2}}))
    assert 0 < alone < runs(lqi)


class Proportional:
    """St deviation proportional to the pitch error, with a history to show copies."""

    name = "p_pitch"

    def __init__(self, gain=10.0):
        self.gain = gain
        self.seen = []
        self.applied_ = []

    def cycle(self, inp):
        self.seen.append((inp.k, inp.t, inp.theta_err))
        u = self.gain * inp.theta_err
        return (u, -u)

    def applied(self, st1, st2):
        self.applied_.append((st1, st2))


def test_a_python_pitch_law_flies_the_foils(repo):
    s = diveplane.load_scenario(repo / PITCH)
    law = Proportional()
    r = diveplane.run(s, pitch_law=law)
    rust = diveplane.run(s)
    # One cycle per flap period, logged as cycles.csv is, and the caller's object untouched
    # (each run flies a copy).
    assert len(r.cycles["k"]) == len(rust.cycles["k"]) > 0
    np.testing.assert_array_equal(r.cycles["t_s"], rust.cycles["t_s"])
    assert law.seen == []
    assert np.all(np.isnan(r.cycles["prediction_error_rad"]))
    assert not np.array_equal(r.cycles["st1_1"], rust.cycles["st1_1"])
    # Deterministic, and both laws at once.
    assert diveplane.run(s, pitch_law=law).timeseries_csv() == r.timeseries_csv()
    both = diveplane.run(s, depth_law=Pid(), pitch_law=law)
    assert np.isfinite(both["z_m"]).all()


def test_pitch_law_errors(repo):
    s = diveplane.load_scenario(repo / PITCH)

    class Raising(Proportional):
        def cycle(self, inp):
            if inp.k == 3:
                raise RuntimeError("boom")
            return Proportional.cycle(self, inp)

    with pytest.raises(SimulationError, match=r'Python pitch law "p_pitch" raised RuntimeError: boom at t = 0\.3') as info:
        diveplane.run(s, pitch_law=Raising())
    assert isinstance(info.value.__cause__, RuntimeError)
    assert len(info.value.cycles["k"]) == 3

    class RaisingInApplied(Proportional):
        def applied(self, st1, st2):
            if self.k == 3:
                raise ValueError("history full")

        def cycle(self, inp):
            self.k = inp.k
            return Proportional.cycle(self, inp)

    # An exception in applied() stops the run at the cycle it was applied in, as one in cycle() does.
    with pytest.raises(SimulationError, match=r'Python pitch law "p_pitch" raised ValueError: history full at t = 0\.3') as info:
        diveplane.run(s, pitch_law=RaisingInApplied())
    assert isinstance(info.value.__cause__, ValueError)
    assert 0.29 - 1e-9 <= info.value.partial["t_s"][-1] <= 0.3 + 1e-9  # not a flap period (0.1 s) later

    class Bad(Proportional):
        def cycle(self, inp):
            return 0.1

    with pytest.raises(DiveplaneError, match=r'pitch law "p_pitch" returned a single number as the Strouhal deviations; it must be two finite numbers \(st1, st2\) at t = 0\.000000 s$'):
        diveplane.run(s, pitch_law=Bad())
    with pytest.raises(DiveplaneError, match=r"field `controller`: a pitch law flies the caudal foils, and this scenario has none"):
        diveplane.run(repo / FIG3, pitch_law=Proportional())
    with pytest.raises(DiveplaneError, match=r"pitch_law: a <class 'object'> has no cycle\(\) method"):
        diveplane.run(s, pitch_law=object())


def test_cycles_equal_the_clis_cycles_csv(repo, cli, tmp_path):
    import io
    import subprocess

    out = tmp_path / "out"
    subprocess.run([str(cli), "run", str(repo / PITCH), "--out", str(out)], check=True, capture_output=True)
    csv = (out / "cycles.csv").read_bytes()
    r = diveplane.run(repo / PITCH)
    assert r.cycles_csv() == csv
    header = csv.split(b"\n", 1)[0].decode().split(",")
    assert list(r.cycles) == header
    # An empty field (no prediction at k = 0) reads as NaN, as the column holds it.
    table = np.genfromtxt(io.BytesIO(csv), delimiter=",", skip_header=1)
    for i, name in enumerate(header):
        np.testing.assert_array_equal(r.cycles[name], table[:, i], err_msg=name)
    assert r.cycles["k"].dtype == np.int64 and r.cycles["clipped"].dtype == bool
    df = r.cycles_to_pandas()
    assert list(df.columns) == header and len(df) == len(table)
    # A run without active foils has no cycles (and the CLI writes no cycles.csv).
    assert all(len(v) == 0 for v in diveplane.run(repo / FIG3).cycles.values())


def test_a_stopped_run_carries_its_partial_samples_as_the_cli_writes_them(repo, cli, tmp_path):
    import io
    import subprocess

    out = tmp_path / "out"
    path = repo / FIG3
    done = subprocess.run([str(cli), "run", str(path), "--out", str(out), "--set", "controller.k1=1e6"], capture_output=True)
    assert done.returncode != 0
    csv = (out / "timeseries.partial.csv").read_bytes()
    with pytest.raises(SimulationError, match=r"diverged at t = ") as info:
        diveplane.run(diveplane.load_scenario(path).with_(controller__k1=1e6))
    partial = info.value.partial
    header = csv.split(b"\n", 1)[0].decode().split(",")
    assert list(partial) == header
    table = np.loadtxt(io.BytesIO(csv), delimiter=",", skiprows=1, ndmin=2)
    for i, name in enumerate(header):
        np.testing.assert_array_equal(partial[name], table[:, i], err_msg=name)
    assert 0 < len(partial["t_s"]) < 4001
    assert partial["t_s"][-1] <= info.value.stopped_at_s
    assert all(len(v) == 0 for v in info.value.cycles.values())


def test_the_lqr_example_dives_the_physical_vehicle_in_a_sea(repo):
    import importlib.util

    spec = importlib.util.spec_from_file_location("lqr_law", repo / "python/examples/lqr_law.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    gains, poles = example.design()
    assert gains.shape == (5,) and np.all(np.real(poles) < 0)
    r = example.fly()
    assert r.scenario.name == "sea_small"
    assert all(np.isfinite(v).all() for v in r.columns.values())
    tail = r.time >= r.time[-1] - 20.0
    assert abs(r["z_m"][tail].mean() - 1.0) < 0.02
    assert np.abs(r["z_m"][tail] - 1.0).max() < 0.1
    assert np.abs(r["delta_mm"]).max() <= 40.0 + 1e-9
