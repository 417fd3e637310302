#!/usr/bin/env bash
# ctest package_deb: the Debian package of this build, extracted into a temporary root and run from
# there (docs/install.md).
#   1. cpack -G DEB in the build folder; the .deb declares its dependencies (dpkg-shlibdeps: Fast DDS,
#      fastcdr, FFTW, SuiteSparse, yaml-cpp, matio, cpp-httplib ...; plus python3-numpy & co, openssl);
#   2. dpkg -x into ROOT (not installed: no root rights on the system needed); the files are in the
#      standard places (usr/bin, usr/share/scantwin, usr/share/man/man1, python dist-packages);
#   3. ROOT/usr/bin/twin run paper_x_axis (a bare name: the extracted scenarios) passes the scenario's
#      expectations, with every child started from ROOT/usr/bin and the profile of ROOT/usr/share;
#   4. python3 -c "import scantwin" with PYTHONPATH into ROOT imports ROOT's module;
#   5. without its profile, an extracted monitor says so in one line (exit 1): no build-tree fallback.
# usage: package_deb.sh BUILD_DIR
set -uo pipefail
build=$(cd "$1" && pwd)
work=$(mktemp -d /tmp/scantwin-deb-XXXXXX)
fail() { echo "FAIL: $*"; echo "(work folder kept: $work)"; exit 1; }

( cd "$build" && cpack -G DEB -B "$work/pkg" ) > "$work/cpack.log" 2>&1 || { tail -20 "$work/cpack.log"; fail "cpack -G DEB"; }
deb=$(ls "$work"/pkg/scantwin_*.deb 2>/dev/null | head -1)
[ -n "$deb" ] || fail "no scantwin_*.deb in $work/pkg"
depends=$(dpkg-deb -f "$deb" Depends)
echo "package: $(basename "$deb") ($(du -k "$deb" | cut -f1) KiB)"
echo "Depends: $depends"
for d in libfastrtps libfastcdr libfftw3 libcholmod libyaml-cpp libmatio libcpp-httplib python3-numpy python3-h5py openssl; do
  grep -q "$d" <<< "$depends" || fail "Depends lacks $d"
done

root="$work/root"
dpkg -x "$deb" "$root" || fail "dpkg -x"
pydir=$(ls -d "$root"/usr/lib/python3*/dist-packages 2>/dev/null | head -1)
for f in usr/bin/designer usr/bin/stage_sim usr/bin/monitor usr/bin/twin \
         usr/share/scantwin/scantwin_dds_profiles.xml usr/share/scantwin/scenarios/paper_x_axis.yaml \
         usr/share/man/man1/twin.1.gz usr/share/man/man1/monitor.1.gz usr/share/man/man1/designer.1.gz \
         usr/share/man/man1/stage_sim.1.gz; do
  [ -e "$root/$f" ] || fail "the package lacks $f"
done
[ -n "$pydir" ] && [ -f "$pydir/scantwin/__init__.py" ] || fail "the package lacks the Python module scantwin"
zcat "$root/usr/share/man/man1/twin.1.gz" | grep -q -- '\\-\\-http\\-allow\\-remote' || fail "twin.1 is not made from twin run --help"

# 3. the main job from the extracted tree, the build tree out of the way of every lookup
env -u SCANTWIN_DDS_PROFILES -u SCANTWIN_DATA_DIR "$root/usr/bin/twin" run paper_x_axis --run-dir "$work/run" \
  > "$work/twin.out" 2>&1
rc=$?
[ $rc -eq 0 ] || { tail -30 "$work/twin.out"; fail "twin run from the extracted package: exit $rc"; }
grep -q "\[FAIL\]" "$work/twin.out" && fail "an expectation failed"
grep -c "\[PASS\]" "$work/twin.out" | grep -qv '^0$' || fail "no expectation checked"
# every child from ROOT, none from the build tree
kids=$(grep -v '^#' "$work/run/commands.txt" | awk '{print $1}' | sort -u)
for k in $kids; do
  case "$k" in "$root"/usr/bin/*) ;; *) fail "a child ran from outside the package: $k";; esac
done
grep -q "$root/usr/share/scantwin/scenarios/paper_x_axis.yaml" "$work/run/commands.txt" ||
  fail "the scenario was not the package's"
echo "twin run from the package: exit 0, $(grep -c '\[PASS\]' "$work/twin.out") expectations passed"

# 4. the Python module from the extracted tree
where=$(PYTHONPATH="$pydir" /usr/bin/python3 -c "import scantwin, os; print(os.path.realpath(scantwin.__file__))") ||
  fail "import scantwin from the package"
case "$where" in "$(realpath "$root")"/*) ;; *) fail "import scantwin found $where, not the package's";; esac
echo "import scantwin: $where"

# 5. a missing profile is one clear line
rm "$root/usr/share/scantwin/scantwin_dds_profiles.xml"
err=$(env -u SCANTWIN_DDS_PROFILES -u SCANTWIN_DATA_DIR "$root/usr/bin/monitor" --insecure --scans 1 2>&1 >/dev/null)
rc=$?
[ $rc -eq 1 ] || fail "monitor without a profile: exit $rc (want 1): $err"
[ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "monitor without a profile: more than one line: $err"
grep -q "no DDS profile scantwin_dds_profiles.xml (looked in $root/usr/share/scantwin/scantwin_dds_profiles.xml)" <<< "$err" ||
  fail "monitor without a profile said: $err"
echo "missing profile: $err"
rm -rf "$work"
echo "package_deb: ok"
