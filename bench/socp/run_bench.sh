#!/bin/sh
# SOCP benchmark: ours vs ECOS (R package ECOSolveR) vs CVXOPT on CCP-shaped problems.
# Usage: [CVXOPT_MAX_CONES=N] bench/socp/run_bench.sh [BUILD_DIR] [ROUNDS]   (default build-socp, 2 rounds)
# Ours and ECOS run interleaved per case (ROUNDS times, min time kept) so that a shared, loaded machine
# affects both alike. Writes bench/socp/RESULTS_socp.md.
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$ROOT/build-socp}
ROUNDS=${2:-2}
WORK=$(mktemp -d /tmp/bench_socp.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
cmake --build "$BUILD" --target bench_socp -j1 >/dev/null  # -j1: the machine is shared
printf 'nproc %s, %s, load average at start: %s' "$(nproc)" \
  "$(lscpu | sed -n 's/^Model name: *//p' | head -1)" "$(cut -d' ' -f1-3 /proc/loadavg)" > "$WORK/machine.txt"
CASES=$("$BUILD/bench/bench_socp" --export "$WORK")
: > "$WORK/ours.txt"
: > "$WORK/ours_warm.txt"
r=1
while [ "$r" -le "$ROUNDS" ]; do
  for c in $CASES; do
    case "$c" in ccp_N100_* | ccp_N1000_F1) reps=3 ;; *) reps=1 ;; esac
    "$BUILD/bench/bench_socp" --case "$c" --reps "$reps" | grep -v '^#' | grep -v '^case' | tee -a "$WORK/ours.txt"
    Rscript "$ROOT/bench/socp/ecos_bench.R" "$WORK" 1e-8 "$reps" "$WORK/ecos8.tsv" "$c"
    Rscript "$ROOT/bench/socp/ecos_bench.R" "$WORK" 1e-6 "$reps" "$WORK/ecos6.tsv" "$c"
    # The single-solve cases again warm: min of 3 solves in one process, ours then ECOS 1e-6 (a fresh
    # process's first solve at N >= 10,000 also pays for first touching its memory, which in this VM
    # costs from ~0.4 to ~2 ms per MB depending on what ran before).
    if [ "$reps" -eq 1 ]; then
      "$BUILD/bench/bench_socp" --case "$c" --reps 3 | grep -v '^#' | grep -v '^case' >> "$WORK/ours_warm.txt"
      Rscript "$ROOT/bench/socp/ecos_bench.R" "$WORK" 1e-6 3 "$WORK/ecos6_warm.tsv" "$c" > /dev/null
    fi
  done
  r=$((r + 1))
done
# CVXOPT only on cases with at most CVXOPT_MAX_CONES cones (default 30000; N = 10,000 takes minutes).
/usr/bin/python3 "$ROOT/bench/socp/cvxopt_bench.py" "$WORK" 1e-8 1 "${CVXOPT_MAX_CONES:-30000}" "$WORK/cvxopt.tsv"
python3 "$ROOT/bench/socp/make_table.py" "$WORK/ours.txt" "$WORK/ecos8.tsv" "$WORK/ecos6.tsv" "$WORK/cvxopt.tsv" \
  "$WORK/machine.txt" "$ROOT/bench/socp/RESULTS_socp.md" "$WORK/ours_warm.txt" "$WORK/ecos6_warm.tsv"
printf 'Load average at end: %s\n' "$(cut -d' ' -f1-3 /proc/loadavg)" >> "$ROOT/bench/socp/RESULTS_socp.md"
echo "wrote $ROOT/bench/socp/RESULTS_socp.md"
