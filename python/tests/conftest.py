"""Shared fixtures: the repository's folders and the ``diveplane`` command line the tests
compare against (``$DIVEPLANE_CLI``, else ``target/release/diveplane``, built if missing)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def cli() -> Path:
    exe = os.environ.get("DIVEPLANE_CLI")
    if exe:
        return Path(exe)
    exe = REPO / "target" / "release" / "diveplane"
    # Always ask cargo: it only relinks when the sources changed, and a stale binary would
    # make the comparisons meaningless.
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "diveplane-cli"], cwd=REPO, check=True)
    return exe


@pytest.fixture(scope="session")
def cli_run(cli, tmp_path_factory):
    """``diveplane run`` into a fresh folder; returns (summary dict, timeseries.csv bytes)."""

    def run(scenario: Path, *sets: str):
        out = tmp_path_factory.mktemp("cli-run")
        args = [str(cli), "run", str(scenario), "--out", str(out), "--force"]
        for s in sets:
            args += ["--set", s]
        subprocess.run(args, check=True, capture_output=True)
        return json.loads((out / "summary.json").read_text()), (out / "timeseries.csv").read_bytes()

    return run


@pytest.fixture(scope="session")
def cli_bench_1000(cli, tmp_path_factory) -> Path:
    """The CLI's sweep folder of ``sweeps/bench_1000.toml`` (2,000 runs)."""
    out = tmp_path_factory.mktemp("cli-bench") / "out"
    subprocess.run(
        [str(cli), "sweep", str(REPO / "sweeps" / "bench_1000.toml"), "--out", str(out), "--threads", "2"],
        check=True,
        capture_output=True,
    )
    return out


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Under CI (CI=true, as .ci/run sets it) a skipped test fails: a missing optional
    dependency (pytest.importorskip) must not pass silently there."""
    outcome = yield
    report = outcome.get_result()
    if os.environ.get("CI") and report.skipped and call.excinfo is not None:
        report.outcome = "failed"
        report.longrepr = f"skipped under CI=true: {call.excinfo.value}"
