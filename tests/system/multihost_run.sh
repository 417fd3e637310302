#!/bin/bash
# A ScanTwin run on several "hosts": stage_sim serve, designer serve and monitor (the processes of
# `twin run`, with its command lines: monitor/launcher/launcher.cpp) each in its own network
# namespace, joined by veth pairs to a Linux bridge that sits in a namespace of its own, so nothing
# touches this machine's interfaces and nothing leaves the namespaces. Addresses 10.77.0.0/24,
# UDPv4 unicast, IPv6 off. Everything is made here and removed on exit (trap), with names unique to
# this run (stmh-<pid>-<random>-<host>), so a crashed earlier run cannot get in the way.
#
#   host       namespace      address      process
#   ds0        ...-ds0        10.77.0.1    fast-discovery-server -i 0 (discovery-server mode)
#   ds1        ...-ds1        10.77.0.2    fast-discovery-server -i 1 (the backup)
#   stage      ...-stage      10.77.0.11   stage_sim serve
#   design     ...-design     10.77.0.12   designer serve
#   mon        ...-mon        10.77.0.13   monitor
#   (bridge)   ...-br         -            br0, the veths' bridge ends v-<host>; the multicast sniffer
#
# Modes:
#   discovery-server  profile idl/scantwin_dds_profiles_discovery_server.xml, discovery through two
#       fast-discovery-server processes (Debian fastdds-tools). DDS-Security off (--insecure): Fast
#       DDS 2.9 cannot authenticate through a discovery server (docs/deploy-multihost.md, measured).
#       stage_sim and designer start and match; then server 0 is killed (SIGKILL) and, after more
#       than a participant lease (2 s), the monitor starts: it can find the others only through
#       server 1, and stage_sim and designer, matched before the kill, must keep exchanging
#       (the scans only start once the monitor is there).
#   secure  profile idl/scantwin_dds_profiles_hosts.xml (SIMPLE discovery to the listed hosts,
#       unicast), DDS-Security on with a PKI of `twin security init`: the default of `twin run`.
#   one-host  the same three processes all in the stage namespace, on the default profile
#       (idl/scantwin_dds_profiles.xml, 127.0.0.1), secure: the single-host reference of the
#       benchmark bench/multihost_bench.sh (traffic then on lo, not eth0).
# Checks (any failure: exit 1): the monitor completes; its report against the single-host golden
# figures and the launcher's expectations (multihost_check.py); no multicast frame crossed the
# bridge (multihost_sniff.py), no process joined a multicast group (ip maddr) or bound the
# multicast ports 7400 + 250 d and 7401 + 250 d (ss -uan).
# Exit 77 (ctest: skipped, with the reason) when not root, or network namespaces, veth or bridges
# are unavailable.
#
# Usage: multihost_run.sh BUILD_DIR SOURCE_DIR MODE [WORK_DIR]
#   WORK_DIR (default: a new temporary folder, removed on success) keeps logs, the report and
#   traffic.txt: bytes each host's interface sent and received during the run (bench/).
set -uo pipefail

build=${1:?usage: multihost_run.sh BUILD_DIR SOURCE_DIR MODE [WORK_DIR]}
src=${2:?usage: multihost_run.sh BUILD_DIR SOURCE_DIR MODE [WORK_DIR]}
mode=${3:?usage: multihost_run.sh BUILD_DIR SOURCE_DIR MODE [WORK_DIR]}
work=${4:-}
case "$mode" in
  discovery-server | secure | one-host) ;;
  *) echo "multihost_run.sh: MODE must be discovery-server, secure or one-host, got '$mode'" >&2; exit 2 ;;
esac
scenario="$src/scenarios/paper_x_axis.yaml"
golden="$src/scenarios/golden/paper_x_axis.json"
python=/usr/bin/python3
fds=/usr/bin/fast-discovery-server
domain=7   # any id: each run has its namespaces to itself
scans=3
timeout_s=90

skip() { echo "SKIPPED multihost_run.sh ($mode): $*"; exit 77; }
fail() { echo "FAIL $*"; status=1; }
die() { fail "$@"; exit 1; }
[[ $(id -u) == 0 ]] || skip "needs root (ip netns add); run as root, as CI does"
command -v ip >/dev/null || skip "no 'ip' (Debian package iproute2)"
[[ -x $fds ]] || skip "no $fds (Debian package fastdds-tools)"
for exe in stage_sim/stage_sim designer/designer monitor/monitor monitor/twin; do
  [[ -x "$build/$exe" ]] || { echo "multihost_run.sh: $build/$exe not built" >&2; exit 2; }
done

prefix="stmh-$$-$RANDOM"
hosts=(ds0 ds1 stage design mon)
declare -A addr=([ds0]=10.77.0.1 [ds1]=10.77.0.2 [stage]=10.77.0.11 [design]=10.77.0.12 [mon]=10.77.0.13)
declare -A pid=()
made_ns=()
keep_work=1
[[ -z "$work" ]] && { work=$(mktemp -d /tmp/scantwin-multihost.XXXXXX); keep_work=0; }
mkdir -p "$work"
status=0

ns() { echo "$prefix-$1"; }
elapsed() { awk -v a="$1" -v b="${2:-$(date +%s.%N)}" 'BEGIN { printf "%.1f", b - a }'; }
inns() { local h=$1; shift; ip netns exec "$(ns "$h")" "$@"; }
# Background processes: setpriv and `ip netns exec` exec the command, so $! is the process itself
# (not a subshell: a signal must reach the process); --pdeathsig KILL ends it with this script even
# when the script itself is killed (ctest's timeout), so none outlives the run (or keeps its lock).
# Never a shell function in the background: bash runs it in a subshell, whose pid $! would be.
bg=(setpriv --pdeathsig KILL ip netns exec)

cleanup() {
  local h
  for h in "${!pid[@]}"; do kill -KILL "${pid[$h]}" 2>/dev/null; done
  for h in "${!pid[@]}"; do wait "${pid[$h]}" 2>/dev/null; done
  # Anything still alive in our namespaces (only what this script started runs there): a process
  # left behind would keep running, and keep the DDS lock ctest or flock gave this script.
  for n in "${made_ns[@]}"; do
    for p in $(ip netns pids "$n" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
  done
  for n in "${made_ns[@]}"; do ip netns del "$n" 2>/dev/null; done
  if ((status == 0 && keep_work == 0)); then rm -rf "$work"; fi
}
trap cleanup EXIT
trap 'status=1; exit 1' INT TERM

# Namespaces left by an earlier run of this script that was killed (its pid gone): removed with
# whatever still runs in them, only those of our own pattern.
for n in $(ip netns list 2>/dev/null | awk '{print $1}' | grep '^stmh-[0-9]*-[0-9]*-' || true); do
  p=${n#stmh-}; p=${p%%-*}
  kill -0 "$p" 2>/dev/null && continue
  for q in $(ip netns pids "$n" 2>/dev/null); do kill -KILL "$q" 2>/dev/null; done
  ip netns del "$n" 2>/dev/null
done

# ---- the network -------------------------------------------------------------------------
addns() {
  ip netns add "$1" 2>"$work/netns.err" || skip "ip netns add failed: $(head -n 1 "$work/netns.err")"
  made_ns+=("$1")
  # IPv6 off before any interface exists (no router solicitations, no MLD: no multicast of ours).
  ip netns exec "$1" sysctl -qw net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1
}
addns "$(ns br)"
ip -n "$(ns br)" link add br0 type bridge 2>"$work/netns.err" || skip "no Linux bridge: $(head -n 1 "$work/netns.err")"
ip -n "$(ns br)" link set br0 up
for h in "${hosts[@]}"; do
  addns "$(ns "$h")"
  # Made inside the bridge's namespace, its peer straight into the host's: never in the root one.
  ip -n "$(ns br)" link add "v-$h" type veth peer name eth0 netns "$(ns "$h")" 2>"$work/netns.err" ||
    skip "no veth: $(head -n 1 "$work/netns.err")"
  ip -n "$(ns br)" link set "v-$h" master br0 up
  ip -n "$(ns "$h")" addr add "${addr[$h]}/24" dev eth0
  ip -n "$(ns "$h")" link set eth0 up
  ip -n "$(ns "$h")" link set lo up
done
echo "namespaces: ${made_ns[*]}"

"${bg[@]}" "$(ns br)" "$python" "$src/tests/system/multihost_sniff.py" "$work/multicast.json" \
  "$work/sniff.ready" >"$work/sniff.log" 2>&1 &
pid[sniff]=$!
for _ in $(seq 50); do [[ -e "$work/sniff.ready" ]] && break; sleep 0.1; done
[[ -e "$work/sniff.ready" ]] || die "multicast sniffer did not start: $(cat "$work/sniff.log")"

# ---- the processes (command lines as `twin run`'s, plus --dds-profiles) --------------------------
run_id=$((RANDOM * 32768 + RANDOM + 1))
if [[ $mode == discovery-server ]]; then
  profiles="$src/idl/scantwin_dds_profiles_discovery_server.xml"
  sec=(--insecure)
else
  profiles="$src/idl/scantwin_dds_profiles_hosts.xml"
  [[ $mode == one-host ]] && profiles="$src/idl/scantwin_dds_profiles.xml"
  "$build/monitor/twin" security init "$work/pki" >"$work/pki.log" 2>&1 || die "twin security init: $(tail -n 1 "$work/pki.log")"
  sec=(--security "$work/pki")
fi
dds=(--domain "$domain" --run-id "$run_id" "${sec[@]}" --dds-profiles "$profiles")
start() {  # start HOST LOG COMMAND...: in HOST's namespace (one-host: all in stage's)
  local h=$1 log=$2; shift 2
  local n; n=$(ns "$h"); [[ $mode == one-host ]] && n=$(ns stage)
  "${bg[@]}" "$n" "$@" >"$work/$log" 2>&1 &
  pid[$h]=$!
  echo "$h (${addr[$h]}): $*" >>"$work/commands.txt"
}
wait_log() {  # wait_log FILE PATTERN SECONDS
  local i
  for ((i = 0; i < $3 * 10; ++i)); do grep -q "$2" "$1" 2>/dev/null && return 0; sleep 0.1; done
  return 1
}
monitor_cmd=("$build/monitor/monitor" "${dds[@]}" --scans "$scans" --after-filter 1 --timeout "$timeout_s"
             --out "$work/report")
t0=$(date +%s.%N)
if [[ $mode == discovery-server ]]; then
  start ds0 ds0.log "$fds" -i 0 -l "${addr[ds0]}" -p 11811
  start ds1 ds1.log "$fds" -i 1 -l "${addr[ds1]}" -p 11811
  wait_log "$work/ds0.log" "Server is running" 10 && wait_log "$work/ds1.log" "Server is running" 10 ||
    { cat "$work"/ds?.log; die "a discovery server did not start"; }
fi
if [[ $mode != discovery-server ]]; then start mon monitor.log "${monitor_cmd[@]}"; fi
start design designer.log "$build/designer/designer" serve "${dds[@]}"
start stage stage_sim.log "$build/stage_sim/stage_sim" serve --scenario "$scenario" "${dds[@]}" --speed max \
  --wait-readers 2 --wait-reader-roles designer,monitor --repeat-disturbance
if [[ $mode == discovery-server ]]; then
  # stage_sim and designer matched (the designer has the FRF), through the servers.
  wait_log "$work/designer.log" "received FRF" 60 || die "the designer never received the FRF"
  kill -KILL "${pid[ds0]}"; wait "${pid[ds0]}" 2>/dev/null; unset 'pid[ds0]'
  left=$(inns ds0 ss -uanpH)
  [[ -z $left ]] || die "server 0's namespace still has sockets after the kill: $left"
  echo "discovery server 0 killed (SIGKILL) at +$(elapsed "$t0") s, after stage_sim and designer matched"
  sleep 3   # more than the 2 s participant lease: whatever depended on server 0 has expired
  start mon monitor.log "${monitor_cmd[@]}"
  echo "monitor started after the kill: it can discover only through server 1"
fi

# ---- the end of the run -----------------------------------------------------------------
wait "${pid[mon]}"; mon_rc=$?; unset 'pid[mon]'
# Multicast memberships and sockets, while stage_sim and designer still run.
mc_port=$((7400 + 250 * domain)); mc_user_port=$((mc_port + 1))
for h in stage design; do
  # 224.0.0.1 (all hosts) is the kernel's own membership of every IPv4 interface.
  groups=$(inns "$h" ip maddr show dev eth0 | awk '$1 == "inet" && $2 != "224.0.0.1" {print $2}' | tr '\n' ' ')
  [[ -z $groups ]] || fail "$h joined multicast group(s) $groups"
  bound=$(inns "$h" ss -uanH | awk -v a=":$mc_port" -v b=":$mc_user_port" '$4 ~ a"$" || $4 ~ b"$" {print $4}' | tr '\n' ' ')
  [[ -z $bound ]] || fail "$h bound the multicast port(s) $bound"
done
echo "multicast: no group joined (ip maddr), ports $mc_port/$mc_user_port unbound (ss -uan) in stage and design: $([[ $status == 0 ]] && echo yes || echo NO)"
for h in stage design ds1; do
  [[ -n ${pid[$h]:-} ]] || continue
  kill -TERM "${pid[$h]}" 2>/dev/null
done
for h in stage design ds1; do
  [[ -n ${pid[$h]:-} ]] || continue
  wait "${pid[$h]}"; rc=$?; unset "pid[$h]"
  # fast-discovery-server ends on SIGTERM with its signal status; the nodes exit 0.
  [[ $h == ds1 || $rc == 0 ]] || fail "$h did not stop cleanly on SIGTERM (status $rc)"
done
# Bytes on each host's interface, once stage_sim and designer have stopped (their scans counted).
t_end=$(date +%s.%N)
for h in stage design mon ds0 ds1; do
  [[ -e /var/run/netns/$(ns "$h") ]] || continue
  for dev in eth0 lo; do
    read -r rx tx < <(inns "$h" sh -c "echo \$(cat /sys/class/net/$dev/statistics/rx_bytes) \$(cat /sys/class/net/$dev/statistics/tx_bytes)")
    echo "$h $dev rx_bytes $rx tx_bytes $tx"
  done
done >"$work/traffic.txt"
echo "seconds $(elapsed "$t0" "$t_end")" >>"$work/traffic.txt"
kill -TERM "${pid[sniff]}"; wait "${pid[sniff]}"; unset 'pid[sniff]'

echo "--- monitor (status $mon_rc)"; tail -n 12 "$work/monitor.log"
[[ $mon_rc == 0 ]] || fail "the monitor did not see $scans scans in ${timeout_s} s (status $mon_rc)"
echo "--- checks"
"$python" "$src/tests/system/multihost_check.py" "$work/report/report.json" "$golden" "$scans" || fail "report checks"
mc=$("$python" -c 'import json,sys; print(json.load(open(sys.argv[1]))["multicast_frames"])' "$work/multicast.json")
if [[ $mc == 0 ]]; then echo "PASS no multicast frame crossed the bridge"; else fail "multicast frames crossed the bridge: $(cat "$work/multicast.json")"; fi
# stage_sim scans once both readers matched (or after 60 s without them: "scanning anyway").
if grep -q "scanning anyway" "$work/stage_sim.log"; then
  fail "stage_sim did not see its two readers (designer, monitor) within 60 s: $(grep "scanning anyway" "$work/stage_sim.log")"
elif [[ $mode == discovery-server && $status == 0 ]]; then
  echo "PASS discovery through the backup: the monitor, started after server 0 was killed, matched" \
       "(stage_sim began scan 1 only then); stage_sim and designer, matched before the kill, exchanged scans and" \
       "the filter set after it"
fi
echo "--- traffic (bytes on each host's interface, $(tail -n 1 "$work/traffic.txt"))"; cat "$work/traffic.txt"
((status == 0)) && echo "multihost_run.sh ($mode): PASS" || { echo "multihost_run.sh ($mode): FAIL (work folder $work)"; keep_work=1; }
exit $status
