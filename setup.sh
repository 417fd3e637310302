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
  chromium fonts-dejavu-core libpng-dev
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

# The main job: run the twin on a scenario (identification + one scan without a
# peak filter, exported in the data formats), then design the x-axis peak filter
# from the exported measured data, as a user would from a real stage's files.
main_job() {
  local scenario=$1
  local out="runs/$(basename "$scenario" .yaml)-$(date -u +%Y%m%dT%H%M%SZ)"
  mkdir -p runs
  log "twin export of $scenario -> $out"
  "$BUILD_DIR/stage_sim/stage_sim" export --scenario "$scenario" --out "$out"
  log "designing the x-axis peak filter from $out/plant.csv, controller.csv, errors.csv"
  local rc=0
  "$BUILD_DIR/designer/designer" design --plant "$out/plant.csv" --controller "$out/controller.csv" \
    --errors "$out/errors.csv" --axis x --out "$out/filter.json" --html "$out/report.html" || rc=$?
  [ -f "$out/filter.json" ] && cat "$out/filter.json" && echo
  log "results in $out (exit $rc)"
  return $rc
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
