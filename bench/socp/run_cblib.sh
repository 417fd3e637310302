#!/bin/bash
# Ours (`designer solve-cbf --json --tol 1e-8`) against ECOS (R's ECOSolveR, 1e-8) and CVXOPT (Debian's
# python3-cvxopt, conelp, 1e-8) on the CBLIB instances and the CBF test problems, one instance and one
# solver at a time, each under `nice -n 10` and `timeout`.
# Usage: bench/socp/run_cblib.sh [BUILD_DIR] [OUT.md]
#   CBLIB_DIR (default /work/shared/socp-cases/cblib) and EXTRA_CBLIB_DIR (default bench/socp/cblib_extra:
#   instances of the same families the solver was not tuned on, its README): *.cbf.gz and *.cbf;
#   EXTRA_DIRS (default tests/data/socp tests/data/socp/general tests/data/socp/netlib
#   tests/data/socp/cblib): *.cbf, a name already taken from an earlier directory skipped (tests/data/socp/cblib
#   holds copies of CBLIB_DIR's); TIMEOUT (default 300 s per solve); CVXOPT_TIMEOUT
#   (default 120 s: conelp's Python loop over the cones); TOL (1e-8); REPS (3): ours and ECOS each solve
#   REPS times in one process and the least CPU time is kept (the machine is shared: the minimum is the
#   least disturbed run).
# Per instance: status, objective error against bench/socp/cblib_reference.tsv, iterations, times.
#   ours cpu_s: CPU time of socp::solve (std::clock, a second run by `bench_socp_cbf --case`); ours
#     solve_s: solve_time_s of `designer solve-cbf` (wall of socp::solve); the process CPU of solve-cbf
#     (start-up and parsing included) is in the .tsv's last column.
#   ECOS cpu_s: user + system CPU of the ECOS_csolve call (system.time; loading the data not timed);
#     ECOS solve_s: ECOS's own timing["runtime"].
#   CVXOPT cpu_s: time.process_time of the conelp call (cvxopt_cblib.py).
#   The problem ECOS and CVXOPT solve is our parsed problem (`bench_socp_cbf --export`: G, h, c, A, b, cones in
#   minimization form), so both solve the same data.
# Objective error: |obj - ref| / max(1, |ref|); for an upper bound, max(0, obj - ref) / max(1, |ref|).
# Summary: geometric mean of cpu ours/ECOS over the instances both solve (ours "solved", ECOS exit 0)
# whose ECOS CPU time is at least 0.01 s (below that R's timer, in ms, says nothing).
# Writes a markdown table with the machine description (nproc, CPU model, load) to OUT.md (default
# bench/socp/RESULTS_cblib.md). Needs Rscript with ECOSolveR (apt-get install r-cran-ecosolver).
set -u
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=$(cd "${1:-$ROOT/build}" && pwd)
OUT=${2:-$ROOT/bench/socp/RESULTS_cblib.md}
CBLIB_DIR=${CBLIB_DIR:-/work/shared/socp-cases/cblib}
EXTRA_CBLIB_DIR=${EXTRA_CBLIB_DIR:-$ROOT/bench/socp/cblib_extra}
EXTRA_DIRS=${EXTRA_DIRS:-"$ROOT/tests/data/socp $ROOT/tests/data/socp/general $ROOT/tests/data/socp/netlib $ROOT/tests/data/socp/cblib"}
TIMEOUT=${TIMEOUT:-300}
CVXOPT_TIMEOUT=${CVXOPT_TIMEOUT:-120}
TOL=${TOL:-1e-8}
REPS=${REPS:-3}
REF="$ROOT/bench/socp/cblib_reference.tsv"
DESIGNER="$BUILD/designer/designer"
EXPORT="$BUILD/bench/bench_socp_cbf"
for exe in "$DESIGNER" "$EXPORT"; do [ -x "$exe" ] || { echo "missing $exe" >&2; exit 2; }; done
Rscript -e 'suppressMessages(library(ECOSolveR))' >/dev/null 2>&1 || { echo "Rscript with ECOSolveR needed" >&2; exit 2; }
/usr/bin/python3 -c 'import cvxopt' 2>/dev/null || { echo "/usr/bin/python3 with cvxopt needed (apt-get install python3-cvxopt)" >&2; exit 2; }
WORK=$(mktemp -d /tmp/run_cblib.XXXXXX)
ROWS="$WORK/rows.tsv"
LOAD_BEFORE=$(cut -d" " -f1-3 /proc/loadavg)
: > "$ROWS"

files=()
declare -A seen
add_file() {
  local name; name=$(basename "$1"); name=${name%.gz}; name=${name%.cbf}
  [ -f "$1" ] && [ -z "${seen[$name]:-}" ] && { seen[$name]=1; files+=("$1"); }
}
for d in "$CBLIB_DIR" "$EXTRA_CBLIB_DIR"; do for f in "$d"/*.cbf.gz "$d"/*.cbf; do add_file "$f"; done; done
for d in $EXTRA_DIRS; do for f in "$d"/*.cbf; do add_file "$f"; done; done

for f in "${files[@]}"; do
  name=$(basename "$f"); name=${name%.gz}; name=${name%.cbf}
  mkdir -p "$WORK/$name/cbf" "$WORK/$name/exp"
  cbf="$WORK/$name/cbf/$name.cbf"
  case "$f" in *.gz) gzip -dc "$f" > "$cbf" ;; *) cp "$f" "$cbf" ;; esac
  # File sense and constant (the export and ECOS work in minimization form without the constant).
  sign=$(awk '/^OBJSENSE/{getline; print ($1=="MAX") ? -1 : 1; exit}' "$cbf"); sign=${sign:-1}
  const=$(awk '/^OBJBCOORD/{getline; print $1; exit}' "$cbf"); const=${const:-0}
  # Ours.
  TIMEFORMAT='%U %S'
  { time nice -n 10 timeout "$TIMEOUT" "$DESIGNER" solve-cbf "$cbf" --json --tol "$TOL" \
      > "$WORK/$name/ours.json" 2> "$WORK/$name/ours.err"; echo $? > "$WORK/$name/ours.rc"; } 2> "$WORK/$name/ours.time"
  # Ours again for the solver's own CPU time (std::clock around socp::solve, bench_socp_cbf --case):
  # the process CPU above includes start-up and parsing (about 0.03 s even for a tiny file).
  nice -n 10 timeout "$TIMEOUT" "$EXPORT" --case "$cbf" --reps "$REPS" --tol "$TOL" > "$WORK/$name/ours_cpu.txt" 2>/dev/null
  # ECOS on the exported problem.
  if "$EXPORT" --export "$WORK/$name/cbf" "$WORK/$name/exp" > /dev/null 2> "$WORK/$name/export.err"; then
    nice -n 10 timeout "$TIMEOUT" Rscript "$ROOT/bench/socp/ecos_cblib.R" "$WORK/$name/exp/$name" "$TOL" "$REPS" \
      > "$WORK/$name/ecos.txt" 2> "$WORK/$name/ecos.err"
    echo $? > "$WORK/$name/ecos.rc"
    nice -n 10 timeout "$CVXOPT_TIMEOUT" /usr/bin/python3 "$ROOT/bench/socp/cvxopt_cblib.py" "$WORK/$name/exp/$name" "$TOL" \
      > "$WORK/$name/cvxopt.txt" 2> "$WORK/$name/cvxopt.err"
    echo $? > "$WORK/$name/cvxopt.rc"
  else
    echo 2 > "$WORK/$name/ecos.rc"
    echo 2 > "$WORK/$name/cvxopt.rc"
  fi
  python3 - "$name" "$WORK/$name" "$REF" "$sign" "$const" >> "$ROWS" <<'PY'
import json, math, sys
name, d, ref, sign, const = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5])
refs = {}
for line in open(ref):
    if line.startswith('#') or not line.strip(): continue
    k, kind, v = line.split('\t'); refs[k] = (kind, float(v))
kind, rv = refs.get(name, ('?', float('nan')))
def err(obj):
    if obj is None or kind not in ('opt', 'ub') or not math.isfinite(obj): return None
    e = (obj - rv) / max(1.0, abs(rv))
    return max(0.0, e) if kind == 'ub' else abs(e)
rc = int(open(d + '/ours.rc').read().strip() or 99)
o = {'status': 'timeout' if rc == 124 else ('error(rc %d)' % rc), 'objective': None, 'iterations': None, 'solve_time_s': None}
try:
    o = json.load(open(d + '/ours.json'))
except Exception:
    pass
try:
    u, s = open(d + '/ours.time').read().split()[-2:]; ocpu = float(u) + float(s)
except Exception:
    ocpu = None
try:
    scpu = float(open(d + '/ours_cpu.txt').read().split()[10])
except Exception:
    scpu = None
erc = int(open(d + '/ecos.rc').read().strip() or 99)
e = {'status': 'timeout' if erc == 124 else ('error(rc %d)' % erc), 'flag': None, 'it': None, 'obj': None, 'rt': None, 'cpu': None}
try:
    t = open(d + '/ecos.txt').read().split()
    e = {'status': t[0], 'flag': int(t[1]), 'it': int(t[2]), 'obj': sign * float(t[3]) + const, 'rt': float(t[4]), 'cpu': float(t[5])}
except Exception:
    pass
crc = int(open(d + '/cvxopt.rc').read().strip() or 99)
cv = {'status': 'timeout' if crc == 124 else ('error(rc %d)' % crc), 'it': None, 'obj': None, 'cpu': None}
try:
    t = open(d + '/cvxopt.txt').read().split()
    cv = {'status': t[0], 'it': int(t[1]) if t[1] != '-' else None,
          'obj': sign * float(t[2]) + const if t[2] != '-' else None, 'cpu': float(t[3])}
except Exception:
    pass
def fmt(v, f):
    return '-' if v is None else f % v
print('\t'.join([name, kind, repr(rv), o['status'], fmt(o.get('objective'), '%.12g'), fmt(err(o.get('objective')), '%.1e'),
                 fmt(o.get('iterations'), '%d'), fmt(scpu, '%.4f'), fmt(o.get('solve_time_s'), '%.4f'),
                 e['status'], fmt(e['obj'], '%.12g'), fmt(err(e['obj']), '%.1e'), fmt(e['it'], '%d'),
                 fmt(e['cpu'], '%.3f'), fmt(e['rt'], '%.4f'), '1' if (o['status'] == 'solved' and e['flag'] == 0) else '0',
                 fmt(ocpu, '%.3f'), cv['status'], fmt(err(cv['obj']), '%.1e'), fmt(cv['it'], '%d'), fmt(cv['cpu'], '%.3f')]))
PY
  tail -1 "$ROWS" | cut -f1,4,6,7,8,10,12,13,14,18,19,20,21 >&2
done

{
  echo "# CBLIB and CBF test problems: ours vs ECOS vs CVXOPT (tol $TOL)"
  echo
  echo "Written by \`bench/socp/run_cblib.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC'), git $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null)$(git -C "$ROOT" diff --quiet 2>/dev/null || echo ' (uncommitted changes)')."
  echo "Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load average before: $LOAD_BEFORE, after: $(cut -d' ' -f1-3 /proc/loadavg)."
  echo "Each solve one at a time under \`nice -n 10\` and \`timeout $TIMEOUT\`; the machine is shared with other engineers' builds and runs, so times are noisy."
  echo
  echo "ours cpu: least CPU time of socp::solve over $REPS solves (std::clock, \`bench_socp_cbf --case --reps $REPS\`); ours solve: solve_time_s of \`designer solve-cbf --json\` (wall of socp::solve). ECOS cpu: least user+sys of $REPS ECOS_csolve calls; ECOS solve: ECOS's timing runtime. CVXOPT cpu: process time of the conelp call (timeout ${CVXOPT_TIMEOUT} s). Objective error: |obj - ref| / max(1, |ref|) (for a reference that is an upper bound, kind ub: max(0, obj - ref) / max(1, |ref|)). Reference: \`bench/socp/cblib_reference.tsv\`."
  echo
  echo "| instance | reference | ours status | ours error | ours it | ours cpu s | ours solve s | ECOS status | ECOS error | ECOS it | ECOS cpu s | ECOS solve s | cpu ours/ECOS | CVXOPT status | CVXOPT error | CVXOPT it | CVXOPT cpu s |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  awk -F'\t' '{ratio = ($8 != "-" && $14 != "-" && $14 > 0) ? sprintf("%.2f", $8 / $14) : "-";
               printf "| %s | %s %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n",
               $1, $2, $3, $4, $6, $7, $8, $9, $10, $12, $13, $14, $15, ratio, $18, $19, $20, $21}' "$ROWS"
  echo
  # Only instances where ECOS's CPU time is at least 0.01 s enter the mean (R's system.time ticks in ms).
  awk -F'\t' '$16 == 1 && $14 >= 0.01 && $8 > 0 {s += log($8 / $14); k++; if ($8 / $14 > mx) mx = $8 / $14}
              END {if (k) printf "Geometric mean of cpu ours/ECOS over the %d instances both solve (ours solved, ECOS exit 0) with ECOS cpu >= 0.01 s: %.3f (largest %.2f).\n", k, exp(s / k), mx;
                   else print "No instance solved by both."}' "$ROWS"
} > "$OUT"
cp "$ROWS" "${OUT%.md}.tsv"
echo "wrote $OUT (work files in $WORK)" >&2
