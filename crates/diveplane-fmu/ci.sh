#!/usr/bin/env bash
# The FMUs' check, run by .ci/run: builds the CLI and the FMU library, installs FMPy (pinned)
# into a fresh venv, and runs crates/diveplane-fmu/tests_py/test_fmu.py: fmpy.validate_fmu on
# the plant and controller FMUs, FMPy's own master on the fig6_waves plant, and the plant
# FMU with the controller FMU closed around it against `diveplane run` of the same scenario
# (docs/fmu.md). Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/../.."
FMPY_VERSION=0.3.32

# One build: the CLI depends on the library, so the two share their features; naming the
# library also copies it to target/release/ beside the binary.
cargo build --release -q -p diveplane-cli -p diveplane-fmu
venv="$(mktemp -d)/venv"
trap 'rm -rf "$(dirname "$venv")"' EXIT
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check --only-binary=:all: "fmpy==$FMPY_VERSION"
"$venv/bin/python" crates/diveplane-fmu/tests_py/test_fmu.py
