"""diveplane.tune is `diveplane tune`: the same tuned file, byte for byte, for a budget and seed,
whatever the thread count; bad input is a DiveplaneError naming the file or argument.

The law is a short copy of scenarios/comparison/eq13.toml (8 s) on a spec with one calm
training run and one held-out run on a +25 % plant, as the Rust tests of the procedure use,
so a tuning takes a few seconds."""

import subprocess
from pathlib import Path

import pytest

import diveplane
from diveplane import DiveplaneError

SPEC = """laws = ["eq13.toml"]
seeds = [1]
[[condition]]
name = "calm"
[[plant]]
name = "nominal"
[[plant]]
name = "plus25"
scale = { z_w = 1.25, m_w = 1.25 }
"""


@pytest.fixture()
def small(repo, tmp_path):
    """(law file, spec file) in a temporary folder; the law names its vehicle relatively."""
    law_dir = tmp_path / "laws"
    (law_dir / "vehicles").mkdir(parents=True)
    for name in ["physical.toml", "physical_foils.csv"]:
        (law_dir / "vehicles" / name).write_bytes((repo / "vehicles" / name).read_bytes())
    text = (repo / "scenarios/comparison/eq13.toml").read_text()
    text = text.replace('"../../vehicles/physical.toml"', '"vehicles/physical.toml"').replace("duration_s = 40.0", "duration_s = 8.0")
    assert 'vehicle = "vehicles/physical.toml"' in text and "duration_s = 8.0" in text
    law = law_dir / "eq13.toml"
    law.write_text(text)
    spec = law_dir / "spec.toml"
    spec.write_text(SPEC)
    return law, spec


def test_tune_writes_the_file_the_command_writes(cli, small, tmp_path):
    law, spec = small
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    cli_file = out_dir / "cli.toml"
    subprocess.run(
        [str(cli), "tune", str(law), "--spec", str(spec), "--out", str(cli_file), "--budget", "3", "--seed", "7"],
        check=True,
        capture_output=True,
    )
    t = diveplane.tune(law, spec=spec, budget=3, seed=7, threads=1)
    py_file = t.write(out_dir / "py.toml")
    assert py_file.read_bytes() == cli_file.read_bytes()
    assert py_file.stat().st_mode == cli_file.stat().st_mode  # not mkstemp's private 0600
    # Elsewhere the vehicle path is rewritten for the new folder; beside the law it is the law's own.
    assert 'vehicle = "../laws/vehicles/physical.toml"' in py_file.read_text()
    assert 'vehicle = "vehicles/physical.toml"' in t.text

    # The thread count changes nothing.
    assert diveplane.tune(diveplane.load_scenario(law), spec=spec, budget=3, seed=7, threads=2).text == t.text

    # The objective: never worse than the start point, both finite; no held-out run stops.
    (start, tuned), ((h0, s0), (h1, s1)) = t.train, t.held_out
    assert tuned <= start < 1000.0 and s0 == s1 == 0 and h0 > 0 and h1 > 0
    assert f"Training objective: {start:.4f}" in t.text and f"-> {h1:.4f} (0 stopped) tuned" in t.text
    assert t.law_path == law and "eq13.toml" in repr(t)

    # The tuned law runs, from the result and from the written file, to the same numbers.
    from_result = diveplane.run(t.scenario).summary
    from_file = diveplane.run(diveplane.load_scenario(py_file)).summary
    assert from_result["max_depth_error_m"] == from_file["max_depth_error_m"]
    assert from_result["max_camber_m"] == from_file["max_camber_m"]


def test_bad_input_names_the_file_or_argument(small, tmp_path):
    law, spec = small
    with pytest.raises(DiveplaneError, match="budget must be an integer between 1 and 100000"):
        diveplane.tune(law, spec=spec, budget=0)
    with pytest.raises(DiveplaneError, match="threads must be between 1 and 1024"):
        diveplane.tune(law, spec=spec, threads=0)
    with pytest.raises(DiveplaneError, match="has overrides: write it with to_toml"):
        diveplane.tune(diveplane.load_scenario(law).with_({"controller.depth.k1": 1e-4}), spec=spec)
    with pytest.raises(DiveplaneError, match="was built from a dict or text"):
        diveplane.tune(diveplane.Scenario.from_toml(law.read_text(), base_dir=law.parent), spec=spec)
    missing = tmp_path / "no_spec.toml"
    with pytest.raises(DiveplaneError, match="no_spec.toml"):
        diveplane.tune(law, spec=missing, budget=1)
    # A law the procedure cannot tune: Eq. (13) with sgn(S), no boundary layer to search.
    text = law.read_text()
    lines = [line for line in text.splitlines() if not line.startswith("boundary_layer_m_s")]
    assert len(lines) == len(text.splitlines()) - 1
    sign = law.parent / "eq13_sign.toml"
    sign.write_text("\n".join(lines) + "\n")
    with pytest.raises(DiveplaneError, match=r"eq13_sign.toml: tuning needs controller.depth.boundary_layer_m_s"):
        diveplane.tune(sign, spec=spec, budget=1)
    # Writing into a folder that does not exist names it.
    t = diveplane.tune(law, spec=spec, budget=1)
    with pytest.raises(DiveplaneError, match="its folder"):
        t.write(tmp_path / "nowhere" / "tuned.toml")


def test_ctrl_c_stops_a_tuning(small):
    import _thread
    import threading
    import time

    law, spec = small
    # Ctrl-C in a notebook arrives as a pending KeyboardInterrupt in the main thread; the
    # budget would otherwise take hours.
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        diveplane.tune(law, spec=spec, budget=100_000, threads=2)
    timer.join()
    assert time.perf_counter() - t0 < 60  # a hang guard: it stops after the runs in flight
