#!/bin/sh
# Checks that two builds of the SOCP solver give bit-identical results: every problem below is solved by
# `designer solve-cbf --json --verbose` of both builds, and the JSON (all fields but solve_time_s, x printed
# with %.17g), the per-iteration log and the exit status must match byte for byte.
# Problems: tests/data/socp/*.cbf; the CBLIB instances in $CBLIB_DIR (*.cbf.gz, each solve limited to
# $CBLIB_TIMEOUT seconds: an instance where either build times out is reported and left out); the cases
# `bench_socp --export` writes (also at --tol 1e-6, the tolerance of the ECOS comparison); and the public
# design case's CCP subproblems (`designer design --export-cbf`, written by the base build), whose
# filter.json (all fields but timings) and exported .cbf files must also match between the builds.
# Usage: bench/socp/compare_bitwise.sh BASE_BUILD NEW_BUILD [WORK_DIR]
# Exit status 0 if everything matches, 1 if anything differs, 2 on a usage or setup error.
set -eu
if [ $# -lt 2 ]; then
  echo "usage: $0 BASE_BUILD NEW_BUILD [WORK_DIR]" >&2
  exit 2
fi
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BASE=$(cd "$1" && pwd)
NEW=$(cd "$2" && pwd)
WORK=${3:-$(mktemp -d /tmp/socp_bitwise.XXXXXX)}
CBLIB_DIR=${CBLIB_DIR:-/work/shared/socp-cases/cblib}
CBLIB_TIMEOUT=${CBLIB_TIMEOUT:-300}
CASE="$ROOT/tests/data/public_paperlike"
for b in "$BASE" "$NEW"; do
  for exe in designer/designer bench/bench_socp; do
    [ -x "$b/$exe" ] || { echo "missing $b/$exe" >&2; exit 2; }
  done
done
mkdir -p "$WORK/problems" "$WORK/bench" "$WORK/public_base" "$WORK/public_new" "$WORK/out"
compared=0
differ=0
skipped=0

# Timings removed: solve_time_s in solve-cbf's JSON; in filter.json any key ending in _s or _seconds or
# containing "time" (values only differ run to run).
strip_solve_json() { sed -E 's/"solve_time_s": [^,}]*[,]? ?//'; }
strip_filter_json() {
  python3 -c '
import json, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if not (k.endswith("_s") or k.endswith("_seconds") or "time" in k)}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
print(json.dumps(strip(json.load(open(sys.argv[1]))), indent=1, sort_keys=True))' "$1"
}

# solve_one BUILD FILE TAG TIMEOUT [extra solve-cbf flags]: writes TAG.json, TAG.log, TAG.rc
solve_one() {
  build=$1 file=$2 tag=$3 limit=$4
  shift 4
  rc=0
  timeout "$limit" "$build/designer/designer" solve-cbf "$file" --json --verbose "$@" \
    > "$tag.raw" 2> "$tag.log" || rc=$?
  strip_solve_json < "$tag.raw" > "$tag.json"
  echo "$rc" > "$tag.rc"
}

# compare FILE NAME TIMEOUT [flags]: solves with both builds and compares.
compare() {
  file=$1 name=$2 limit=$3
  shift 3
  solve_one "$BASE" "$file" "$WORK/out/$name.base" "$limit" "$@"
  solve_one "$NEW" "$file" "$WORK/out/$name.new" "$limit" "$@"
  if [ "$(cat "$WORK/out/$name.base.rc")" = 124 ] || [ "$(cat "$WORK/out/$name.new.rc")" = 124 ]; then
    # The iteration log is written as it goes: compare the iterations both builds reached.
    nb=$(wc -l < "$WORK/out/$name.base.log") nn=$(wc -l < "$WORK/out/$name.new.log")
    common=$((nb < nn ? nb : nn))
    if [ "$(head -n "$common" "$WORK/out/$name.base.log")" = "$(head -n "$common" "$WORK/out/$name.new.log")" ]; then
      echo "TIMEOUT  $name (over ${limit} s, left out; the first $common log lines are the same)"
    else
      echo "TIMEOUT  $name (over ${limit} s, left out; the logs differ within their first $common lines)"
      differ=$((differ + 1))
    fi
    skipped=$((skipped + 1))
    return
  fi
  compared=$((compared + 1))
  for part in json log rc; do
    if ! cmp -s "$WORK/out/$name.base.$part" "$WORK/out/$name.new.$part"; then
      echo "DIFFERS  $name ($part): diff $WORK/out/$name.base.$part $WORK/out/$name.new.$part"
      differ=$((differ + 1))
      return
    fi
  done
  if [ -s "$WORK/out/$name.new.json" ]; then
    what=$(sed -E 's/^\{"status": "([a-z_]+)".*"iterations": ([0-9]+).*/\1, \2 iterations/' "$WORK/out/$name.new.json")
  else
    what="exit $(cat "$WORK/out/$name.new.rc"): $(head -c 120 "$WORK/out/$name.new.log")"
  fi
  echo "same     $name ($what)"
}

echo "== tests/data/socp"
for f in "$ROOT"/tests/data/socp/*.cbf; do
  compare "$f" "data_$(basename "$f" .cbf)" 600
done

echo "== CBLIB ($CBLIB_DIR, timeout ${CBLIB_TIMEOUT} s per solve)"
for g in "$CBLIB_DIR"/*.cbf.gz; do
  [ -e "$g" ] || continue
  f="$WORK/problems/$(basename "$g" .gz)"
  gzip -dc "$g" > "$f"
  compare "$f" "cblib_$(basename "$f" .cbf)" "$CBLIB_TIMEOUT"
done

echo "== bench_socp --export (base build's generator)"
(cd "$WORK/bench" && "$BASE/bench/bench_socp" --export "$WORK/bench" > /dev/null)
for f in "$WORK"/bench/*.cbf; do
  compare "$f" "bench_$(basename "$f" .cbf)" 1200
  compare "$f" "bench_$(basename "$f" .cbf)_tol1e-6" 1200 --tol 1e-6
done

echo "== public case CCP subproblems (designer design --export-cbf)"
design() {
  "$1/designer/designer" design --plant "$CASE/plant.csv" --controller "$CASE/controller.csv" \
    --errors "$CASE/errors.csv" --axis x --config "$CASE/design.yaml" --export-cbf "$2/cbf" \
    --out "$2/filter.json" --report none
}
mkdir -p "$WORK/public_base/cbf" "$WORK/public_new/cbf"
design "$BASE" "$WORK/public_base"
design "$NEW" "$WORK/public_new"
strip_filter_json "$WORK/public_base/filter.json" > "$WORK/public_base/filter.stripped.json"
strip_filter_json "$WORK/public_new/filter.json" > "$WORK/public_new/filter.stripped.json"
compared=$((compared + 1))
if cmp -s "$WORK/public_base/filter.stripped.json" "$WORK/public_new/filter.stripped.json"; then
  echo "same     filter.json"
else
  echo "DIFFERS  filter.json: diff $WORK/public_base/filter.stripped.json $WORK/public_new/filter.stripped.json"
  differ=$((differ + 1))
fi
compared=$((compared + 1))
if diff -r -q "$WORK/public_base/cbf" "$WORK/public_new/cbf" > /dev/null; then
  echo "same     exported subproblems ($(ls "$WORK/public_base/cbf" | wc -l) .cbf files)"
else
  echo "DIFFERS  exported subproblems: diff -r $WORK/public_base/cbf $WORK/public_new/cbf"
  differ=$((differ + 1))
fi
for f in "$WORK"/public_base/cbf/*.cbf; do
  compare "$f" "public_$(basename "$f" .cbf)" 600
done

echo "== $compared compared, $differ differ, $skipped left out (timeout); outputs in $WORK/out"
[ "$differ" -eq 0 ]
