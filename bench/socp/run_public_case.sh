#!/bin/sh
# SOCP benchmark on the REAL CCP subproblems of the public case (tests/data/public_paperlike with its
# design.yaml): `designer design --export-cbf` writes every full subproblem the bisection and the CCP
# solve (25: 12 alpha steps, 1-4 CCP steps each), and each is solved by ours, ECOS (1e-8 and 1e-6) and
# CVXOPT (1e-8), ours and ECOS interleaved per subproblem, ROUNDS times (min kept).
# Usage: bench/socp/run_public_case.sh [BUILD_DIR] [ROUNDS]   (default build, 2 rounds)
# Writes bench/socp/RESULTS_public.md.
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$ROOT/build}
ROUNDS=${2:-2}
CASE="$ROOT/tests/data/public_paperlike"
WORK=$(mktemp -d /tmp/bench_public.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
cmake --build "$BUILD" --target designer bench_socp_cbf -j2 >/dev/null
printf 'nproc %s, %s, load average at start: %s' "$(nproc)" \
  "$(lscpu | sed -n 's/^Model name: *//p' | head -1)" "$(cut -d' ' -f1-3 /proc/loadavg)" > "$WORK/machine.txt"
"$BUILD/designer/designer" design --plant "$CASE/plant.csv" --controller "$CASE/controller.csv" \
  --errors "$CASE/errors.csv" --axis x --config "$CASE/design.yaml" --export-cbf "$WORK/cbf" \
  --out "$WORK/filter.json" > "$WORK/design.txt"
CASES=$("$BUILD/bench/bench_socp_cbf" --export "$WORK/cbf" "$WORK/trip")
: > "$WORK/ours.txt"
r=1
while [ "$r" -le "$ROUNDS" ]; do
  for c in $CASES; do
    "$BUILD/bench/bench_socp_cbf" --case "$WORK/cbf/$c.cbf" --reps 3 | tee -a "$WORK/ours.txt"
    Rscript "$ROOT/bench/socp/ecos_bench.R" "$WORK/trip" 1e-8 3 "$WORK/ecos8.tsv" "$c" >/dev/null
    Rscript "$ROOT/bench/socp/ecos_bench.R" "$WORK/trip" 1e-6 3 "$WORK/ecos6.tsv" "$c" >/dev/null
  done
  r=$((r + 1))
done
/usr/bin/python3 "$ROOT/bench/socp/cvxopt_bench.py" "$WORK/trip" 1e-8 1 30000 "$WORK/cvxopt.tsv" >/dev/null
python3 "$ROOT/bench/socp/make_public_table.py" "$WORK/ours.txt" "$WORK/ecos8.tsv" "$WORK/ecos6.tsv" \
  "$WORK/cvxopt.tsv" "$WORK/machine.txt" "$WORK/design.txt" "$ROOT/bench/socp/RESULTS_public.md"
printf '\nLoad average at end: %s\n' "$(cut -d' ' -f1-3 /proc/loadavg)" >> "$ROOT/bench/socp/RESULTS_public.md"
echo "wrote $ROOT/bench/socp/RESULTS_public.md"
