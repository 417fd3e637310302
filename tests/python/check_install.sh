#!/usr/bin/env bash
# `cmake --install` of the Python component into a temporary prefix, then the installed package (not
# the build tree's) solves a small SOCP and reads a data file.
#   check_install.sh BUILD_DIR PYTHON INSTALL_SUBDIR DATA_DIR
set -euo pipefail
build=$1 python=$2 sub=$3 data=$4
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" --component python > /dev/null
test -f "$prefix/$sub/__init__.py" || { echo "check_install: $prefix/$sub/__init__.py not installed"; exit 1; }
cd "$prefix"  # nothing of the build tree on sys.path
PYTHONPATH="$prefix/$(dirname "$sub")" PYTHONDONTWRITEBYTECODE=1 "$python" - "$prefix/$sub" "$data" <<'PY'
import sys, numpy as np, scantwin
assert scantwin.__file__.startswith(sys.argv[1]), scantwin.__file__
# minimize x s.t. x >= 2 (l = 1): x = 2
r = scantwin.socp.solve(np.array([1.0]), np.array([[-1.0]]), np.array([-2.0]), {"l": 1, "q": []})
assert r["status"] == "solved" and abs(r["x"][0] - 2.0) < 1e-7, r
p = scantwin.read_plant_csv(sys.argv[2] + "/public_paperlike/plant.csv")
assert p.values.shape == (1000, 6, 6)
print("installed scantwin %s from %s: solves and reads" % (scantwin.version(), scantwin.__file__))
PY
