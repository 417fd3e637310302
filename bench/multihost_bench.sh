#!/bin/bash
# Single host vs several hosts, side by side in one run (issue 22, items 2 and 4): the default
# scenario at --speed max, REPS times in each mode of tests/system/multihost_run.sh, interleaved:
#   one-host          stage_sim, designer, monitor in one namespace, default profile (127.0.0.1), secure
#   secure            each in its own namespace, idl/scantwin_dds_profiles_hosts.xml, secure
#   discovery-server  each in its own namespace, two discovery servers (server 0 killed), insecure
# Per run: the latency from the end of scan 1 (its last chunk written) to the filter set applied on
# the stage (stage_sim's own figure: "applied filter set 1 from scan K (X s after the end of scan 1)"),
# the design time (designer: "designed in X s"), and the bytes per second each host's interface
# carried over the run (eth0 in/out per process; one-host: lo, all processes together).
# Root needed (network namespaces). Run under the DDS lock:
#   flock /tmp/scantwin-dds.lock bash bench/multihost_bench.sh build [REPS]
set -uo pipefail
build=${1:?usage: multihost_bench.sh BUILD_DIR [REPS]}
reps=${2:-2}
src=$(cd "$(dirname "$0")/.." && pwd)
out=$(mktemp -d /tmp/scantwin-multihost-bench.XXXXXX)
for ((r = 1; r <= reps; ++r)); do
  for mode in one-host secure discovery-server; do
    bash "$src/tests/system/multihost_run.sh" "$build" "$src" "$mode" "$out/$mode-$r" >"$out/$mode-$r.log" 2>&1
    echo "$mode run $r: $(tail -n 1 "$out/$mode-$r.log")"
  done
done
/usr/bin/python3 - "$out" "$reps" <<'EOF'
import re, sys, os
out, reps = sys.argv[1], int(sys.argv[2])
print(f"\n| mode | run | scan 1 end -> filter applied (s) | design (s) | run (s) | scans | stage_sim out / in (MB/s) | designer in (MB/s) | monitor in (MB/s) | servers in+out (kB/s) | stage_sim out per scan (MB) | at real time (MB/s) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for r in range(1, reps + 1):
    for mode in ("one-host", "secure", "discovery-server"):
        d = f"{out}/{mode}-{r}"
        try:
            stage = open(f"{d}/stage_sim.log").read()
            design = open(f"{d}/designer.log").read()
            traffic = open(f"{d}/traffic.txt").read().splitlines()
        except OSError as e:
            print(f"| {mode} | {r} | failed: {e} |")
            continue
        lat = re.search(r"applied filter set 1 from scan \d+ \(([0-9.]+) s after the end of scan 1\)", stage)
        dt = re.search(r"designed in ([0-9.]+) s", design)
        secs = float(traffic[-1].split()[1])
        n = re.search(r"stopping after (\d+) scans", stage)
        scans = int(n.group(1)) if n else 0
        sim = re.search(r"scan 1 done \(design 0, \d+ chunks, ([0-9.]+) s simulated", stage)
        scan_s = float(sim.group(1)) if sim else float("nan")
        t = {}
        for line in traffic[:-1]:
            h, dev, _, rx, _, tx = line.split()
            t[(h, dev)] = (int(rx), int(tx))
        mb = lambda b: f"{b / secs / 1e6:.1f}"
        if mode == "one-host":
            lo = t[("stage", "lo")]
            out_b = lo[1]
            cols = [f"{mb(lo[1])} (lo, all)", "-", "-", "-"]
        else:
            st, de, mo = t[("stage", "eth0")], t[("design", "eth0")], t[("mon", "eth0")]
            out_b = st[1]
            srv = sum(sum(t[(h, "eth0")]) for h in ("ds0", "ds1") if (h, "eth0") in t)
            cols = [f"{mb(st[1])} / {mb(st[0])}", mb(de[0]), mb(mo[0]),
                    f"{srv / secs / 1e3:.1f}" if mode == "discovery-server" else "-"]
        # Per scan (speed-independent): what one stage costs the network at --speed 1.
        per_scan = out_b / scans / 1e6 if scans else float("nan")
        cols += [f"{per_scan:.2f}", f"{per_scan / scan_s:.3f}"]
        print(f"| {mode} | {r} | {lat.group(1) if lat else 'n/a'} | {dt.group(1) if dt else 'n/a'} | {secs:.1f} | {scans} | " + " | ".join(cols) + " |")
EOF
echo "(work folders in $out)"
