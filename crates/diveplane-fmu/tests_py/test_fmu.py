"""The FMUs of `diveplane export-fmu` in a real FMI 2.0 importer, FMPy (docs/fmu.md).

Run by crates/diveplane-fmu/ci.sh (from .ci/run) in a fresh venv with FMPy pinned; also
runnable with pytest. Needs the release build (target/release/diveplane and the FMU library).

- fmpy.validate_fmu finds no problem in the plant and controller FMUs;
- FMPy's own master (simulate_fmu) runs the plant FMU of scenarios/physical/fig6_waves.toml;
- the plant FMU with the controller FMU closed around it, stepped at the law's period T, is
  the sampled-data loop `diveplane run` simulates for the same scenario: the law ticks on the
  state at t = kT and its command is held over [kT, (k+1)T] in both, so the co-simulation adds
  no zero-order-hold error of its own; they agree to TOL_SAMPLED (measured: round-off);
- against the continuous-time loop (the same law evaluated inside every RK4 stage, as
  scenarios/physical/fig6_waves.toml runs Eq. 13), the difference is the zero-order hold of
  the camber at the communication step, bounded by TOL_ZOH_M.
"""

import csv
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[3]
BIN = Path(os.environ.get("DIVEPLANE_BIN", ROOT / "target" / "release" / "diveplane"))
LOOP = ROOT / "crates" / "diveplane-fmu" / "tests_py" / "closed_loop.toml"
FIG6 = ROOT / "scenarios" / "physical" / "fig6_waves.toml"

# FMU loop against `diveplane run` of the same sampled scenario: the same arithmetic but for
# the communication times (k T in the master, k T in the simulator, both computed, never
# accumulated) and the flap-cycle boundaries, which end the FMU's RK4 steps (not the
# simulator's, whose foils are held): round-off, amplified by the loop's gains.
TOL_SAMPLED = {"z_m": 1e-10, "w_m_s": 1e-10, "q_rad_s": 1e-9, "theta_rad": 1e-10, "delta_m": 1e-10}
# FMU loop (law sampled at T = 20 ms, command held) against the continuous-time law: the
# zero-order hold delays the command by T/2 on average; over the 1 m dive in the Section C
# wave it moves the depth by millimetres.
TOL_ZOH_M = 0.01

WORK = Path(tempfile.mkdtemp(prefix="diveplane-fmu-test-"))


def diveplane(*args):
    out = subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


def export(scenario, name, controller=False):
    path = WORK / name
    if not path.exists():
        diveplane("export-fmu", scenario, "--out", path, *(["--controller"] if controller else []))
    return path


def run_csv(scenario, name):
    out = WORK / name
    diveplane("run", scenario, "--out", out)
    with open(out / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


class Slave:
    """One FMU, instantiated and initialised in FMPy."""

    def __init__(self, path, name, stop):
        md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=extract(str(path)),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0, stopTime=stop)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def get(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set(self, names, values):
        self.fmu.setReal([self.vr[n] for n in names], list(values))

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


MEASURED = ["z", "w", "q", "theta", "delta", "f_p", "m_p", "f_p_mean", "m_p_mean"]


def fmu_loop(stop=40.0, period=0.02):
    """The plant FMU under the controller FMU, Gauss-Seidel at the law's period: at t = kT the
    controller ticks on the plant's outputs, then the plant steps with its command held."""
    plant = Slave(export(LOOP, "plant.fmu"), "plant", stop)
    law = Slave(export(LOOP, "controller.fmu", controller=True), "controller", stop)
    n = round(stop / period)
    out = {k: np.zeros(n + 1) for k in ["z", "w", "q", "theta", "delta"]}
    for k, v in zip(out, plant.get(list(out))):
        out[k][0] = v
    for k in range(n):
        t = k * period
        law.set(MEASURED, plant.get(MEASURED))
        law.fmu.doStep(t, period)
        (command,) = law.get(["camber_cmd"])
        plant.set(["camber_cmd"], [command])
        plant.fmu.doStep(t, period)
        for name, v in zip(out, plant.get(list(out))):
            out[name][k + 1] = v
    plant.close()
    law.close()
    return out


def test_validate_fmu_finds_no_problem():
    for path in [export(FIG6, "fig6.fmu"), export(LOOP, "plant.fmu"), export(LOOP, "controller.fmu", True)]:
        assert validate_fmu(str(path)) == [], path


def test_fmpy_simulates_the_fig6_plant():
    # FMPy's own master, the camber command at its start value 0: the vehicle is pushed by
    # the Section C wave and its foils only, and stays near the surface-parallel start.
    result = simulate_fmu(
        str(export(FIG6, "fig6.fmu")), stop_time=4.0, output_interval=0.01, output=["z", "theta", "zdot_f", "f_d"]
    )
    assert len(result) == 401
    for name in ["z", "theta", "zdot_f", "f_d"]:
        assert np.all(np.isfinite(result[name])), name
    assert 0.005 < np.max(np.abs(result["zdot_f"])) < 0.1
    assert np.max(np.abs(result["z"])) < 0.5


def test_the_fmu_loop_is_the_sampled_loop_diveplane_runs():
    fmu = fmu_loop()
    ref = run_csv(LOOP, "run_sampled")
    # The run samples every 20 ms, the period: one row per communication point.
    assert len(ref["t_s"]) == len(fmu["z"])
    names = {"z_m": "z", "w_m_s": "w", "q_rad_s": "q", "theta_rad": "theta", "delta_m": "delta"}
    worst = {col: float(np.max(np.abs(fmu[name] - ref[col]))) for col, name in names.items()}
    print("FMU loop vs diveplane run (sampled):", {k: f"{v:.2e}" for k, v in worst.items()})
    for col, tol in TOL_SAMPLED.items():
        assert worst[col] <= tol, (col, worst[col], tol)
    # The dive happened: 1 m in 40 s.
    assert abs(fmu["z"][-1] - 1.0) < 0.05


def test_the_zero_order_hold_error_against_the_continuous_law():
    fmu = fmu_loop()
    text = LOOP.read_text().split("[vehicle_computer]")[0]
    vehicle = (LOOP.parent / "../../../vehicles/physical.toml").resolve()
    text = text.replace('vehicle = "../../../vehicles/physical.toml"', f'vehicle = "{vehicle}"')
    continuous = WORK / "continuous.toml"
    continuous.write_text(text)
    ref = run_csv(continuous, "run_continuous")
    dz = float(np.max(np.abs(fmu["z"] - ref["z_m"])))
    print(f"FMU loop (T = 20 ms) vs the continuous-time law: max |dz| = {dz:.2e} m")
    assert 1e-5 < dz <= TOL_ZOH_M  # the hold is there (a sampled run would give 0) and small


if __name__ == "__main__":
    tests = [v for k, v in sorted(globals().items()) if k.startswith("test_")]
    for test in tests:
        test()
        print("passed", test.__name__)
    print(f"diveplane-fmu FMPy checks: {len(tests)} passed, 0 failed")
    sys.exit(0)
