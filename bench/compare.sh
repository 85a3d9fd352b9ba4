#!/usr/bin/env bash
# Compares diveplane with what users would pick instead, on the fig3_nominal closed loop:
# SciPy solve_ivp (RK45, rtol 1e-8, atol 1e-10) and python-control (nlsys +
# input_output_response, at its defaults and at rtol 1e-8). Checks that they agree with
# diveplane (max |z| difference below 1e-6 m), times them side by side in one run, and
# times the sweep throughput at 1 and 2 threads.
set -euo pipefail
cd "$(dirname "$0")/.."
work=target/bench
mkdir -p "$work"
if [ ! -x "$work/venv/bin/python" ]; then
  python3 -m venv "$work/venv"
  "$work/venv/bin/pip" install --quiet --upgrade pip
  "$work/venv/bin/pip" install --quiet numpy scipy control
fi
cargo build --release --quiet
bin=target/release/diveplane
scenario=scenarios/paper/fig3_nominal.toml
"$bin" export-model "$scenario" > "$work/model.json"
ours=$("$bin" time "$scenario" --rtol 1e-8 --atol 1e-10 --repeat 50 --csv "$work/ours.csv")
seconds=$(echo "$ours" | "$work/venv/bin/python" -c 'import json,sys; print(json.load(sys.stdin)["seconds_per_run"])')
echo "## fig3_nominal: one closed-loop run"
echo
"$work/venv/bin/python" bench/fig3_python.py "$work/model.json" "$work/ours.csv" "$seconds"
echo
echo "## Sweep throughput (sweeps/bench_1000.toml, 2,000 runs)"
echo
echo "| threads | wall time | runs/s |"
echo "|---|---|---|"
declare -A wall
for t in 1 2; do
  rm -rf "$work/sweep_t$t"
  start=$(date +%s.%N)
  "$bin" sweep sweeps/bench_1000.toml --out "$work/sweep_t$t" --threads "$t" 2>/dev/null
  end=$(date +%s.%N)
  wall[$t]=$(python3 -c "print($end - $start)")
  printf '| %s | %.2f s | %.0f |\n' "$t" "${wall[$t]}" "$(python3 -c "print(2000 / ${wall[$t]})")"
done
printf '\nspeed-up at 2 threads: %.2fx\n' "$(python3 -c "print(${wall[1]} / ${wall[2]})")"
cmp -s "$work/sweep_t1/runs.parquet" "$work/sweep_t2/runs.parquet" && echo "runs.parquet is bit-identical at 1 and 2 threads"
