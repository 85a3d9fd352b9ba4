"""Single runs from Python against ``diveplane run``: the same summary.json values and the
same timeseries.csv, bit for bit, and the numpy columns equal to the CSV's numbers."""

import io
import sys
import threading
import time

import numpy as np
import pytest

import diveplane

SCENARIOS = [
    "scenarios/paper/fig3_nominal.toml",
    "scenarios/paper/fig6_waves.toml",
    "scenarios/combined/pitch_setpoint.toml",
    "scenarios/comparison/lqi.toml",
]


@pytest.mark.parametrize("name", SCENARIOS)
def test_run_equals_cli_run(repo, cli_run, name):
    summary, csv = cli_run(repo / name)
    result = diveplane.run(diveplane.load_scenario(repo / name))
    assert result.summary == summary
    assert result.timeseries_csv() == csv
    # The CSV's floats are shortest round-trip text, so parsing them gives the same bits.
    table = np.loadtxt(io.BytesIO(csv), delimiter=",", skiprows=1, ndmin=2)
    header = csv.split(b"\n", 1)[0].decode().split(",")
    assert header == list(result.columns)
    # The columns every run has, in order; the law's own (e.g. s_sliding) come between them.
    assert [c for c in header if c in diveplane.TIMESERIES_COLUMNS] == list(diveplane.TIMESERIES_COLUMNS)
    for i, column in enumerate(header):
        np.testing.assert_array_equal(result[column], table[:, i], err_msg=column)


def test_overrides_equal_cli_set(repo, cli_run):
    path = repo / "scenarios/paper/fig3_nominal.toml"
    summary, csv = cli_run(path, "controller.k1=2", "command.lambda_c=0.6")
    assert summary["overrides"] == {"controller.k1": "2", "command.lambda_c": "0.6"}
    s = diveplane.load_scenario(path).with_({"controller.k1": 2, "command.lambda_c": 0.6})
    result = s.run()
    # The overrides too, as the CLI's summary.json records them.
    assert result.summary == summary
    assert result.timeseries_csv() == csv
    # The keyword form is the same override.
    kw = diveplane.load_scenario(path).with_(controller__k1=2, command__lambda_c=0.6)
    assert kw.run().summary == summary
    # A changed gain changes the run (the override is not ignored).
    assert summary != diveplane.run(path).summary


def test_with_returns_a_copy_and_leaves_the_original(repo):
    s = diveplane.load_scenario(repo / "scenarios/paper/fig3_nominal.toml")
    t = s.with_({"controller.switching": {"kind": "sign"}})
    assert s.to_dict()["controller"]["switching"] == {"kind": "saturation", "epsilon": 0.01}
    assert t.to_dict()["controller"]["switching"] == {"kind": "sign"}
    assert s.with_() is s


def test_from_dict_and_from_toml_equal_the_file(repo):
    path = repo / "scenarios/paper/fig3_nominal.toml"
    from_file = diveplane.load_scenario(path)
    d = from_file.to_dict()
    assert d["vehicle"] == "../../vehicles/paper.toml"
    from_dict = diveplane.Scenario.from_dict(d, base_dir=path.parent)
    from_text = diveplane.Scenario.from_toml(path.read_text(), base_dir=path.parent)
    assert from_dict.path is None and from_dict.base_dir == path.parent
    expected = from_file.run()
    for s in (from_dict, from_text):
        r = s.run()
        assert r.summary == expected.summary
        assert r.timeseries_csv() == expected.timeseries_csv()


def test_runs_are_deterministic(repo):
    s = diveplane.load_scenario(repo / "scenarios/paper/fig6_waves.toml")
    a, b = s.run(), s.run()
    for name in a.columns:
        assert a[name].tobytes() == b[name].tobytes()


def test_result_arrays_and_pandas(repo):
    r = diveplane.run(repo / "scenarios/paper/fig3_nominal.toml")
    assert len(r) == 4001 and r.time[0] == 0.0 and r.time[-1] == 40.0
    assert r["z_m"].dtype == np.float64 and not r["z_m"].flags.writeable
    np.testing.assert_array_equal(r["delta_mm"], r["delta_m"] * 1e3)
    df = r.to_pandas()
    assert list(df.columns) == list(r.columns)
    assert {"s_sliding", "b_star_m_s3_per_m"} <= set(df.columns)  # the Eq. (56) law's own columns
    np.testing.assert_array_equal(df["z_m"].to_numpy(), r["z_m"])
    with pytest.raises(KeyError, match="no column 'depth'"):
        r["depth"]


def test_plot_draws_the_paper_layout(repo, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    r = diveplane.run(repo / "scenarios/paper/fig3_nominal.toml")
    fig = r.plot()
    axes = [ax for ax in fig.axes if ax.get_visible()]
    titles = [p["title"] for p in r.panels()]
    assert [ax.get_title() for ax in axes] == titles
    # Fig. 3's four panels, with the pitch rate apart from the heave velocity (its own unit).
    assert titles[0].startswith("(a)") and len(titles) == 5 and titles[4].startswith("(e) pitch rate")
    # Panel (a) holds z_a, z and y_r, with the run's depth as its second line.
    np.testing.assert_array_equal(axes[0].lines[1].get_ydata(), r["z_m"])
    fig.savefig(tmp_path / "fig3.png")
    assert (tmp_path / "fig3.png").stat().st_size > 10_000
    fig4 = r.plot(layout="fig4")
    assert len([ax for ax in fig4.axes if ax.get_visible()]) == 2
    with pytest.raises(diveplane.DiveplaneError, match="unknown figure layout"):
        r.plot(layout="fig9")


def test_run_releases_the_gil(repo):
    s = diveplane.load_scenario(repo / "scenarios/paper/fig3_slow.toml")
    ticks = 0
    running = threading.Event()
    done = threading.Event()

    def count():
        nonlocal ticks
        running.set()
        while not done.is_set():
            ticks += 1

    t = threading.Thread(target=count)
    t.start()
    running.wait()
    start = ticks
    t0 = time.perf_counter()
    s.run()
    elapsed = time.perf_counter() - t0
    during = ticks - start
    done.set()
    t.join()
    # With the GIL held for the whole run the counter could not move; released, it
    # counts throughout (hundreds of thousands of ticks per second).
    assert elapsed > 0.01
    assert during > 1000, (during, elapsed)


def test_a_diverging_run_raises_simulation_error(repo):
    # Gains have no plausible range (a command as fast as lambda_c = 20 1/s is refused as input).
    s = diveplane.load_scenario(repo / "scenarios/paper/fig3_nominal.toml").with_({"controller.k1": 1e6})
    with pytest.raises(diveplane.SimulationError, match=r"diverged at t = .* theta_m"):
        s.run()
    assert issubclass(diveplane.SimulationError, diveplane.DiveplaneError)


def test_a_run_after_with_is_titled_and_summarised_with_its_overrides(repo):
    s = diveplane.load_scenario(repo / "scenarios/paper/fig3_nominal.toml")
    plain = s.run()
    assert "overrides" not in plain.summary and plain.title == "fig3_nominal"
    r = s.with_(controller__k1=2).with_({"command.lambda_c": 0.6, "controller.k1": 3}).run()
    # The last value of each key, sorted by key, as the CLI's title and summary.json give them.
    assert r.summary["overrides"] == {"command.lambda_c": "0.6", "controller.k1": "3"}
    assert r.title == "fig3_nominal [set command.lambda_c = 0.6, controller.k1 = 3]"


def test_a_missing_extra_is_named(repo, monkeypatch):
    r = diveplane.run(repo / "scenarios/paper/fig3_nominal.toml")
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r'diveplane\[plot\]'):
        r.plot()
    with pytest.raises(ImportError, match=r'diveplane\[pandas\]'):
        r.to_pandas()


def test_the_loaders_warnings_are_python_warnings(repo):
    import tomllib as _toml  # CPython 3.11 in the test venv
    import warnings

    fig6 = repo / "scenarios/physical/fig6_waves.toml"
    # The shipped file warns nothing ...
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert diveplane.load_scenario(fig6).warnings == []
    # ... but its Eq. (13) gains, set for the physical vehicle's B_21, on the paper vehicle do,
    # as `diveplane run` prints "warning: ...".
    d = _toml.loads(fig6.read_text())
    d["vehicle"] = str(repo / "vehicles/paper.toml")
    with pytest.warns(diveplane.DiveplaneWarning, match=r"set_for_b21.*times"):
        s = diveplane.Scenario.from_dict(d, base_dir=fig6.parent)
    assert len(s.warnings) >= 1 and any("set_for_b21" in w for w in s.warnings)
