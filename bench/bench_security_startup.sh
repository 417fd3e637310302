#!/usr/bin/env bash
# What DDS-Security costs a run (issue 18): `twin run` of a scenario, secure (default: a PKI made
# afresh in the run folder) and --insecure, interleaved, N times each. Per run: the wall time of the
# whole `twin run`, the PKI's making (openssl), and from the monitor's report the time from its start
# to stage_sim's first scan_done event (participants created, authenticated, matched, identification,
# scan 1). Run it under the machine-wide DDS lock:
#   flock /tmp/scantwin-dds.lock bash bench/bench_security_startup.sh [SCENARIO] [N]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
twin=${TWIN:-$root/build/monitor/twin}
scenario=${1:-$root/scenarios/paper_x_axis.yaml}
n=${2:-3}
out=$(mktemp -d /tmp/bench_security.XXXXXX)
py=/usr/bin/python3
printf '%-9s %3s %10s %10s %16s\n' mode run "wall s" "PKI ms" "1st scan done s"
for i in $(seq 1 "$n"); do
  for mode in secure insecure; do
    dir=$out/$mode-$i
    flags=()
    [ "$mode" = insecure ] && flags=(--insecure)
    t0=$(date +%s.%N)
    "$twin" run "$scenario" --run-dir "$dir" "${flags[@]}" > "$dir.log" 2>&1 || { echo "twin run failed: $dir.log"; exit 1; }
    t1=$(date +%s.%N)
    pki=$(grep -o 'made for this run in [0-9]* ms' "$dir/summary.txt" | grep -o '[0-9]*' || echo 0)
    first=$($py -c "import json,sys; e=json.load(open('$dir/report/report.json'))['events']; print(min(x['t_s'] for x in e if x['process']=='stage_sim' and x['event']=='scan_done'))")
    printf '%-9s %3d %10.2f %10s %16.2f\n' "$mode" "$i" "$(echo "$t1 - $t0" | bc)" "$pki" "$first"
  done
done
rm -rf "$out"
