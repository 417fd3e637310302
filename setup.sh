#!/usr/bin/env bash
# ScanTwin setup: installs the Debian 12 packages it needs (idempotent), builds
# with CMake (Release, -j2), then runs the main job or the tests.
#
#   ./setup.sh run  [SCENARIO]  install, build, run the main job (default scenario)
#   ./setup.sh test             install, build, run every test (ctest)
#   ./setup.sh build            install and build only
set -euo pipefail
cd "$(dirname "$0")"

BUILD_DIR=${SCANTWIN_BUILD_DIR:-build}
JOBS=${SCANTWIN_JOBS:-2}
PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libfftw3-dev libsuitesparse-dev liblapack-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev
  libfastrtps-dev libfastcdr-dev fastddsgen default-jre-headless fastdds-tools
  iproute2 procps
  iptables  # tests only: test_system LossyNetwork.* drops 20 % of the UDP packets on a private namespace's loopback
  chromium fonts-dejavu-core libpng-dev libtinyxml2-dev
  openssl  # `twin security init` / `twin run`: the run's DDS-Security PKI (CA, identities, signed documents)
  clang-14 libclang-rt-14-dev  # ctest fuzz_short: libFuzzer harnesses with ASan + UBSan (tests/fuzz)
  libmatio-dev                               # run.mat and designer --mat (MAT v7.3 = HDF5)
  pybind11-dev python3-dev python3-numpy     # the Python module scantwin (docs/python.md)
  python3-scipy python3-h5py python3-yaml    # scantwin.socp.read_cbf (scipy.sparse), load_mat (h5py), config= + options
  python3-pytest python3-cvxopt python3-matplotlib  # tests only: pytest, the reference solver, the example's plot
  cyclonedds-dev cyclonedds-tools            # tests only: the Cyclone DDS subscriber (idlc) of tests/interop
  libcpp-httplib-dev                         # monitor --http: the live page's server (read-only, loopback by default)
  help2man                                   # the man pages of cmake --install, made from each --help at build time
  dpkg-dev file                              # cpack -G DEB: dpkg-shlibdeps (the .deb's library dependencies) finds ELF files with file
  faketime                                   # tests only: the expired-certificate attacker's clock (libfaketime, tests/monitor/launcher)
  gdb                                        # twin run: a child that does not stop on SIGTERM has its threads' stacks written to its log before the SIGKILL
)

log() { printf '[setup] %s\n' "$*"; }

install_deps() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    log "all ${#PACKAGES[@]} Debian packages present"
    return
  fi
  log "installing: ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
  cmake --build "$BUILD_DIR" -j"$JOBS"
}

# The main job, on a scenario:
#  1. the distributed twin over Fast DDS (`twin run`): stage_sim serve identifies the
#     plant and scans, designer serve designs the peak filter from what it receives,
#     the twin checks and applies it, the monitor reports the RMS before/after;
#  2. the same design offline from exported files, as a user does with a real stage's
#     data, with the HTML design report (sensitivity, Nyquist, errors, spectra, RMS).
main_job() {
  local scenario=$1
  local out="runs/$(basename "$scenario" .yaml)-$(date -u +%Y%m%dT%H%M%SZ)"
  mkdir -p "$out"
  local rc=0
  if [ -x "$BUILD_DIR/monitor/twin" ]; then
    log "distributed twin: twin run $scenario (run folder $out/twin)"
    # the same disturbance realization before and after the filter, so the other axes' few-% changes
    # (paper Fig. 18) are the filter's and not a new random draw
    "$BUILD_DIR/monitor/twin" run "$scenario" --repeat-disturbance --run-dir "$out/twin" || rc=$?
  fi
  log "offline: stage_sim export of $scenario -> $out/export"
  "$BUILD_DIR/stage_sim/stage_sim" export --scenario "$scenario" --out "$out/export"
  log "offline: designing the x-axis peak filter from $out/export/{plant,controller,errors}.csv"
  local drc=0
  "$BUILD_DIR/designer/designer" design --plant "$out/export/plant.csv" --controller "$out/export/controller.csv" \
    --errors "$out/export/errors.csv" --axis x --out "$out/export/filter.json" --html "$out/report.html" || drc=$?
  log "results in $out: twin/summary.txt, twin/report.html (the run: after = measured), twin/report/, export/filter.json, report.html (offline design: after = eq. 29 prediction) (twin exit $rc, design exit $drc)"
  [ $rc -ne 0 ] && return $rc
  return $drc
}

cmd=${1:-run}
case "$cmd" in
  build) install_deps; build ;;
  test)
    install_deps; build
    cd "$BUILD_DIR"
    ctest --output-on-failure -j"$JOBS" --timeout 600
    ;;
  run)
    install_deps; build
    shift || true
    main_job "${1:-scenarios/paper_x_axis.yaml}"
    ;;
  *) echo "usage: $0 {run [SCENARIO]|test|build}" >&2; exit 2 ;;
esac
