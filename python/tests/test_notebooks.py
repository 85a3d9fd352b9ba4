"""The notebooks of python/examples/ run headless and show what they say they show.

Each notebook is executed by nbclient on an ipykernel started with this interpreter (so with the
installed package, not whatever "python3" kernel a user has registered), in python/examples/, with
one extra probe cell appended (not saved) that prints the notebook's results as JSON. The tests
compare those results with the command line's (`diveplane run`, `diveplane sweep`): the same code, so
the summaries are equal, not merely close; check the figures the notebook drew (inline PNGs, the
non-interactive inline backend); and check that the committed notebooks carry no outputs.

The runner and kernel are in python/requirements-examples.txt. Without them the tests skip, except
under CI (CI=true), where a missing runner is a failure rather than a silent skip.
"""

import base64
import importlib
import json
import os
import struct
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
NOTEBOOKS = sorted(EXAMPLES.glob("*.ipynb"))
PROBE = "DIVEPLANE-NOTEBOOK-PROBE "
KERNEL = "diveplane-notebook-test"
# A notebook's own time on the 2-core machine is 3-6 s; a cell that takes this long is stuck.
CELL_TIMEOUT_S = 300


def need(module: str):
    if os.environ.get("CI"):
        return importlib.import_module(module)
    return pytest.importorskip(module, reason="pip install -r python/requirements-examples.txt")


@pytest.fixture(scope="module")
def kernel_dir(tmp_path_factory) -> Path:
    """A kernelspec whose kernel is this interpreter's ipykernel."""
    need("ipykernel")
    root = tmp_path_factory.mktemp("kernels")
    spec = root / KERNEL
    spec.mkdir()
    argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    (spec / "kernel.json").write_text(json.dumps({"argv": argv, "display_name": KERNEL, "language": "python"}))
    return root


def execute(name: str, probe: str, kernel_dir: Path):
    """Runs examples/NAME with PROBE appended; returns (executed notebook, probe dict, seconds)."""
    nbformat = need("nbformat")
    nbclient = need("nbclient")
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import KernelManager

    nb = nbformat.read(EXAMPLES / name, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell(probe))
    km = KernelManager(kernel_name=KERNEL, kernel_spec_manager=KernelSpecManager(kernel_dirs=[str(kernel_dir)]))
    client = nbclient.NotebookClient(nb, km=km, timeout=CELL_TIMEOUT_S, resources={"metadata": {"path": str(EXAMPLES)}})
    t0 = time.perf_counter()
    client.execute()  # raises CellExecutionError, with the cell and its traceback, if a cell fails
    seconds = time.perf_counter() - t0
    lines = [
        line[len(PROBE):]
        for out in nb.cells[-1].outputs
        if out.get("name") == "stdout"
        for line in out["text"].splitlines()
        if line.startswith(PROBE)
    ]
    assert len(lines) == 1, nb.cells[-1].outputs
    return nb, json.loads(lines[0]), seconds


def probe_source(fields: str, before: str = "") -> str:
    """A cell that runs BEFORE, then prints the kernel's interpreter, its matplotlib backend and FIELDS."""
    return (
        "import json as _json, sys as _sys, matplotlib as _mpl\n"
        f"{before}\n"
        f"print({PROBE!r} + _json.dumps({{'executable': _sys.executable, 'backend': _mpl.get_backend(), {fields}}}))"
    )


def images(nb) -> list[tuple[int, int]]:
    """(width, height) of every PNG the notebook's cells displayed, read from the PNG header."""
    sizes = []
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            if "image/png" in data:
                png = base64.b64decode(data["image/png"])
                assert png[:8] == b"\x89PNG\r\n\x1a\n"
                sizes.append(struct.unpack(">II", png[16:24]))
    return sizes


def check_kernel(probe):
    assert probe["executable"] == sys.executable  # the venv's python, with the installed package
    # ipykernel's inline backend (named "inline" by matplotlib >= 3.9): non-interactive, PNG outputs.
    assert probe["backend"] in {"inline", "module://matplotlib_inline.backend_inline"}, probe["backend"]


def without_overrides(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k != "overrides"}


def test_notebooks_are_committed_without_outputs():
    nbformat = need("nbformat")
    names = [p.name for p in NOTEBOOKS]
    assert names == ["fig3.ipynb", "fmu_fmpy.ipynb", "monte_carlo.ipynb", "own_vehicle_sea.ipynb"]
    for path in NOTEBOOKS:
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
        assert nb.metadata.kernelspec.name == "python3", path.name
        for i, cell in enumerate(nb.cells):
            if cell.cell_type == "code":
                assert cell.outputs == [] and cell.execution_count is None, f"{path.name}: cell {i} has outputs"
            assert not cell.get("attachments"), f"{path.name}: cell {i} has attachments"
        assert path.stat().st_size < 20_000, path.name


def test_fig3_notebook(repo, cli_run, kernel_dir):
    nb, probe, _ = execute(
        "fig3.ipynb",
        probe_source("'summary': result.summary, 'metrics': metrics.to_dict(orient='index'), "
                     "'axes': sum(ax.has_data() for ax in figure.axes), 'panels': len(result.panels())"),
        kernel_dir,
    )
    check_kernel(probe)
    # The CLI's layout (five panels with data for Fig. 3) and the depth-error figure, drawn inline.
    assert probe["axes"] == probe["panels"] == 5
    sizes = images(nb)
    assert len(sizes) == 2 and all(w >= 600 and h >= 200 for w, h in sizes), sizes

    cli_summary, _ = cli_run(repo / "scenarios/paper/fig3_nominal.toml")
    assert probe["summary"] == cli_summary  # the same run: every value equal

    m = probe["metrics"]
    depth, camber, settling = m["max depth error z_em [cm]"], m["max camber delta_m [mm]"], m["settling, 2 % of z* [s]"]
    # The paper's values, from the scenario file's [paper] table.
    assert (depth["paper"], camber["paper"], settling["paper"]) == pytest.approx((2.5, 26.3, 18.0), rel=1e-12)
    # Ours: the CLI's, in the table's units (to 1e-12, the unit conversion's rounding) ...
    assert depth["ours"] == pytest.approx(100 * cli_summary["max_depth_error_m"], rel=1e-12)
    assert camber["ours"] == pytest.approx(1000 * cli_summary["max_camber_m"], rel=1e-12)
    assert settling["ours"] == cli_summary["settling_time_s"]
    # ... and the README's "Results against the paper": 2.25 cm, 26.3 mm, 20.4 s.
    assert round(depth["ours"], 2) == 2.25 and round(camber["ours"], 1) == 26.3 and round(settling["ours"], 1) == 20.4
    assert depth["ours / paper"] == pytest.approx(depth["ours"] / 2.5, rel=1e-12)


def test_own_vehicle_sea_notebook(repo, cli_run, kernel_dir, tmp_path):
    nb, probe, _ = execute(
        "own_vehicle_sea.ipynb",
        probe_source("'vehicle_toml': wide_path.read_text(), 'vehicle_path': str(wide_path), "
                     "'summaries': {n: r.summary for n, r in runs.items()}, "
                     "'b21': {n: float(a.b[1]) for n, a in analyses.items()}"),
        kernel_dir,
    )
    check_kernel(probe)
    sizes = images(nb)
    assert len(sizes) == 1 and sizes[0][0] >= 600, sizes

    # The modified vehicle is a valid vehicle file that the CLI flies to the same numbers.
    vehicle = tmp_path / "physical_wide_fin.toml"
    vehicle.write_text(probe["vehicle_toml"])
    sea = repo / "scenarios/seas/physical_moderate.toml"
    base_cli, _ = cli_run(sea)
    wide_cli, _ = cli_run(sea, f'vehicle="{vehicle}"')
    base_nb, wide_nb = probe["summaries"]["physical"], probe["summaries"]["physical_wide_fin"]
    assert base_nb == base_cli
    assert without_overrides(wide_nb) == without_overrides(wide_cli)
    assert wide_nb["overrides"] == {"vehicle": json.dumps(probe["vehicle_path"])}

    # What the notebook says: wider fins, more heave force per metre of camber (about 1.5 times),
    # and less camber for about the same depth keeping.
    ratio = probe["b21"]["physical_wide_fin"] / probe["b21"]["physical"]
    assert 1.4 < ratio < 1.7, ratio
    assert wide_nb["max_camber_mm"] < 0.75 * base_nb["max_camber_mm"]
    assert wide_nb["depth_rms_after_m"] == pytest.approx(base_nb["depth_rms_after_m"], rel=0.1)


def test_monte_carlo_notebook(cli_bench_1000, kernel_dir, tmp_path):
    out = tmp_path / "notebook_runs.parquet"
    nb, probe, _ = execute(
        "monte_carlo.ipynb",
        probe_source("'rows': len(runs), 'columns': list(runs.columns), "
                     "'wave_camber_mm': runs[runs.waves == 'Section C wave'].max_camber_mm.median(), "
                     "'wave_depth_error_m': runs[runs.waves == 'Section C wave'].max_depth_error_m.max()",
                     before=f"import pyarrow.parquet as _pq\n_pq.write_table(table, {str(out)!r})"),
        kernel_dir,
    )
    check_kernel(probe)
    sizes = images(nb)
    assert len(sizes) == 2 and all(w >= 400 for w, _ in sizes), sizes
    # 100 plants of bench_1000, calm and waves: sample m depends only on (seed, m), so the
    # notebook's table is the first 200 rows of the CLI's runs.parquet of the full sweep.
    assert probe["rows"] == 200 and "waves" in probe["columns"]
    # What its text says: in the wave the law asks for about a metre of camber (the paper
    # vehicle's calibrated unit, docs/fig6_camber.md), and the depth error stays within a few cm.
    assert 500 < probe["wave_camber_mm"] < 2000, probe["wave_camber_mm"]
    assert probe["wave_depth_error_m"] < 0.1, probe["wave_depth_error_m"]
    table = pq.read_table(out)
    cli = pq.read_table(cli_bench_1000 / "runs.parquet")
    assert table.schema.equals(cli.schema)
    assert table.equals(cli.slice(0, 200))


def test_fmu_fmpy_notebook(cli, kernel_dir, monkeypatch):
    need("fmpy")
    monkeypatch.setenv("DIVEPLANE_BIN", str(cli))  # the kernel inherits it: the suite's executable
    nb, probe, _ = execute(
        "fmu_fmpy.ipynb",
        probe_source("'problems': {k: list(map(str, v)) for k, v in problems.items()}, 'worst': worst, "
                     "'zoh_dz_m': zoh_dz_m, 'rows': len(cosim), 'z_final': float(cosim['z'].iloc[-1]), "
                     "'open_loop_rows': len(open_loop)"),
        kernel_dir,
    )
    check_kernel(probe)
    sizes = images(nb)
    assert len(sizes) == 2 and all(w >= 600 for w, _ in sizes), sizes
    # FMPy's validation finds nothing in either FMU, and its master ran the plant for 20 s.
    assert probe["problems"] == {"fig6_plant.fmu": [], "fig6_law.fmu": []}
    assert probe["open_loop_rows"] == 1001
    # The co-simulation is the sampled loop diveplane runs: round-off (docs/fmu.md's tolerances),
    # over the whole 40 s dive to 1 m; against the continuous-time law, the zero-order hold.
    assert probe["rows"] == 2001
    for name, worst in probe["worst"].items():
        assert worst <= (1e-9 if name == "q" else 1e-10), (name, worst)
    assert 1e-5 < probe["zoh_dz_m"] < 0.01
    assert abs(probe["z_final"] - 1.0) < 0.05
