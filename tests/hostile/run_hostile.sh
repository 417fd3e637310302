#!/usr/bin/env bash
# Hostile inputs of issue 19 against the real executables: each case gives the expected exit status and
# a regular expression the ONE stderr line must match; for exit 2 also "stderr is one line", "no output
# written" (the --out path does not exist afterwards) and "no temporary left behind" (*.tmp*, *.partial-*).
# Every case runs under `timeout` and an address-space limit, so a hang or memory growth fails it.
#
#   run_hostile.sh BUILD_DIR SOURCE_DIR [CASE_NAME_REGEX]
set -u
BUILD=$(cd "${1:?build dir}" && pwd)
SRC=$(cd "${2:?source dir}" && pwd)
ONLY=${3:-.}
DESIGNER=$BUILD/designer/designer
STAGE_SIM=$BUILD/stage_sim/stage_sim
TWIN=$BUILD/monitor/twin
D=$SRC/tests/data/public_paperlike
W=$(mktemp -d /tmp/scantwin-hostile.XXXXXX)
trap 'rm -rf "$W"' EXIT
MEM_KB=${SCANTWIN_HOSTILE_MEM_KB:-3000000}  # 3 GB of address space per process
pass=0
fail=0
failed=()

# check NAME EXPECTED_RC REGEX OUT_PATH -- COMMAND...
check() {
  local name=$1 want=$2 regex=$3 out=$4
  shift 5
  [[ $name =~ $ONLY ]] || return 0
  local case_dir=$W/case
  rm -rf "$case_dir"
  mkdir -p "$case_dir"
  local rc
  (ulimit -v "$MEM_KB"; cd "$case_dir" && exec timeout -k 5 ${TIMEOUT:-30} "$@") >"$W/stdout" 2>"$W/stderr" </dev/null
  rc=$?
  local err problems=""
  err=$(cat "$W/stderr")
  [[ $rc == "$want" ]] || problems+=" exit $rc (want $want);"
  local last
  last=$(grep -v '^$' "$W/stderr" | tail -n 1)
  [[ $last =~ $regex ]] || problems+=" message does not match /$regex/;"
  if [[ $want == 2 ]]; then
    local lines
    lines=$(grep -c -v '^$' "$W/stderr")
    [[ $lines == 1 ]] || problems+=" $lines stderr lines (want 1);"
    [[ -z $out || ! -e $out ]] || problems+=" output $out was written;"
  fi
  local left
  left=$(find "$W" -name '*.tmp[0-9]*' -o -name '*.partial-*' 2>/dev/null | head -3)
  [[ -z $left ]] || problems+=" left behind: $left;"
  find "$W" \( -name '*.tmp[0-9]*' -o -name '*.partial-*' \) -exec rm -rf {} + 2>/dev/null
  if [[ -z $problems ]]; then
    pass=$((pass + 1))
    echo "ok   $name"
  else
    fail=$((fail + 1))
    failed+=("$name")
    echo "FAIL $name:$problems"
    echo "     stderr: $(head -c 600 "$W/stderr" | tr '\n' '|')"
  fi
  [[ $out == "$W"/* ]] && rm -rf "$out"
  return 0
}

DES=("$DESIGNER" design --controller "$D/controller.csv" --axis x --report none)
GOOD=(--plant "$D/plant.csv" --errors "$D/errors.csv")
OUT=$W/out.json

# ---- data files derived from the good ones
edit_first_row() {  # edit_first_row SRC DST COLUMN_INDEX(1-based) VALUE: replace one value of the first data row
  awk -F, -v OFS=, -v c="$3" -v v="$4" 'done || /^#/ || !hdr { if (!/^#/ && !hdr) hdr = 1; print; next }
       { $c = v; print; done = 1 }' "$1" >"$2"
}
edit_first_row "$D/plant.csv" "$W/p_huge.csv" 2 1.797e308
edit_first_row "$D/plant.csv" "$W/p_denormal.csv" 2 4.9e-324
edit_first_row "$D/plant.csv" "$W/p_1e308.csv" 2 1e308  # said "internal error: linearization point gives |v| = 0"
edit_first_row "$D/errors.csv" "$W/e_huge.csv" 3 1e200
edit_first_row "$D/errors.csv" "$W/e_neg_huge.csv" 3 -1e200
{
  echo "t_s,region,x,y,tz,z,tx,ty"
  for k in 0 1 2 3 4 5 6 7 8 9; do echo "${k}e-324,1,$k,0,0,0,0,0"; done
} >"$W/e_tiny_dt.csv"
printf '\xEF\xBB\xBF' >"$W/p_bom.csv"
cat "$D/plant.csv" >>"$W/p_bom.csv"
tr '\n' '\r' <"$D/plant.csv" >"$W/p_cr.csv"
truncate -s 10G "$W/p_sparse.csv"
mkfifo "$W/fifo"
mkdir "$W/dir"

check plant_1e308 2 'p_huge\.csv:[1-9][0-9]*: .*P_x_x_re' "$OUT" -- "${DES[@]}" --plant "$W/p_huge.csv" --errors "$D/errors.csv" --out "$OUT"
check plant_4.9e-324 2 'p_denormal\.csv:[1-9][0-9]*: .*P_x_x_re' "$OUT" -- "${DES[@]}" --plant "$W/p_denormal.csv" --errors "$D/errors.csv" --out "$OUT"
check plant_1e308_exact 2 'p_1e308\.csv:[1-9][0-9]*: .*P_x_x_re' "$OUT" -- "${DES[@]}" --plant "$W/p_1e308.csv" --errors "$D/errors.csv" --out "$OUT"
check errors_+1e200 2 'e_huge\.csv:[1-9][0-9]*: .*column .x.' "$OUT" -- "${DES[@]}" --plant "$D/plant.csv" --errors "$W/e_huge.csv" --out "$OUT"
check errors_-1e200 2 'e_neg_huge\.csv:[1-9][0-9]*: .*column .x.' "$OUT" -- "${DES[@]}" --plant "$D/plant.csv" --errors "$W/e_neg_huge.csv" --out "$OUT"
check errors_dt_5e-324 2 'e_tiny_dt\.csv:[1-9][0-9]*: .*t_s' "$OUT" -- "${DES[@]}" --plant "$D/plant.csv" --errors "$W/e_tiny_dt.csv" --out "$OUT"
check omega_1e12 2 '--omega' "$OUT" -- "${DES[@]}" "${GOOD[@]}" --omega 1e12 --out "$OUT"
check omega_1e-300 2 '--omega' "$OUT" -- "${DES[@]}" "${GOOD[@]}" --omega 1e-300 --out "$OUT"
check plant_bom 0 '^$' "" -- "${DES[@]}" --plant "$W/p_bom.csv" --errors "$D/errors.csv" --out "$W/bom.json"
check plant_cr_only 2 'p_cr\.csv:1: carriage return' "$OUT" -- "${DES[@]}" --plant "$W/p_cr.csv" --errors "$D/errors.csv" --out "$OUT"
check plant_dev_zero 2 '^/dev/zero:0: .*not a regular file' "$OUT" -- "${DES[@]}" --plant /dev/zero --errors "$D/errors.csv" --out "$OUT"
check plant_sparse_10G 2 'p_sparse\.csv:0: .*larger than' "$OUT" -- "${DES[@]}" --plant "$W/p_sparse.csv" --errors "$D/errors.csv" --out "$OUT"
TIMEOUT=20 check plant_fifo_no_writer 2 'fifo:0: .*FIFO' "$OUT" -- "${DES[@]}" --plant "$W/fifo" --errors "$D/errors.csv" --out "$OUT"
check plant_directory 2 'dir:0: is a directory' "$OUT" -- "${DES[@]}" --plant "$W/dir" --errors "$D/errors.csv" --out "$OUT"
check plant_missing 2 'nope\.csv:0: cannot open' "$OUT" -- "${DES[@]}" --plant "$W/nope.csv" --errors "$D/errors.csv" --out "$OUT"
check out_is_input 2 'plant\.csv:0: --out: is the --plant input' "" -- "${DES[@]}" "${GOOD[@]}" --out "$D/plant.csv"
check out_is_errors 2 'errors\.csv:0: --out: is the --errors input' "" -- "${DES[@]}" "${GOOD[@]}" --out "$D/errors.csv"
check out_is_controller 2 'controller\.csv:0: --out: is the --controller input' "" -- "${DES[@]}" "${GOOD[@]}" --out "$D/controller.csv"
check out_proc 2 '/proc/x:0: --out: cannot write here' "" -- "${DES[@]}" "${GOOD[@]}" --out /proc/x
check out_dev_null 2 '/dev/null:0: --out: cannot write here: exists and is not a regular file' "" -- "${DES[@]}" "${GOOD[@]}" --out /dev/null
check out_directory 2 'dir:0: --out: cannot write here: is a directory' "" -- "${DES[@]}" "${GOOD[@]}" --out "$W/dir"

# ---- design.yaml
printf 'gm_db: 4\n---\npm_deg: 20\n' >"$W/two_docs.yaml"
{ printf 'gm_db: '; for _ in $(seq 3000); do printf '['; done; echo; } >"$W/deep.yaml"
printf 'gm_db: 4\ngm_db: 5\n' >"$W/dup.yaml"
check design_yaml_second_document 2 'two_docs\.yaml:[1-9][0-9]*: a second YAML document' "$OUT" -- "${DES[@]}" "${GOOD[@]}" --config "$W/two_docs.yaml" --out "$OUT"
check design_yaml_deep_nesting 2 'deep\.yaml:[0-9]+: .*nest' "$OUT" -- "${DES[@]}" "${GOOD[@]}" --config "$W/deep.yaml" --out "$OUT"
check design_yaml_duplicate_key 2 'dup\.yaml:2: .*gm_db' "$OUT" -- "${DES[@]}" "${GOOD[@]}" --config "$W/dup.yaml" --out "$OUT"
printf ',gm_db: 4o:_dz h\n2' >"$W/comma.yaml"  # found by fuzz_design_yaml: YAML::LoadAll looped forever
TIMEOUT=10 check design_yaml_leading_comma_hang 2 'comma\.yaml:1: YAML syntax error' "$OUT" -- "${DES[@]}" "${GOOD[@]}" --config "$W/comma.yaml" --out "$OUT"
check design_yaml_dev_zero 2 '^/dev/zero:0: .*not a regular file' "$OUT" -- "${DES[@]}" "${GOOD[@]}" --config /dev/zero --out "$OUT"

# ---- solve-cbf
printf 'VER\n3\nOBJSENSE\nMIN\nVAR\n1 1\nF 1\nCON\n1 1\nL+ 1\nOBJACOORD\n1\n0 1\nACOORD\n1\n0 0 1\nBCOORD\n1\n0 -1\n' >"$W/good.cbf"
printf 'VER\n3\nOBJSENSE\nMIN\nVAR\n100000000 1\nF 100000000\nCON\n0 0\nOBJACOORD\n1\n0 1\n# a tiny file that declares 1e8 variables\n' >"$W/huge_var.cbf"
printf 'VER\n3\nVAR\n1 1\nF 1\nCON\n100000000 1\nL+ 100000000\n' >"$W/huge_con.cbf"
check cbf_good 0 '^$' "" -- "$DESIGNER" solve-cbf "$W/good.cbf"
check cbf_process_substitution 0 '^$' "" -- bash -c "exec '$DESIGNER' solve-cbf <(cat '$W/good.cbf')"
check cbf_declares_1e8_variables 2 'huge_var\.cbf:[1-9][0-9]*: .*dimension' "" -- "$DESIGNER" solve-cbf "$W/huge_var.cbf"
check cbf_declares_1e8_rows 2 'huge_con\.cbf:[1-9][0-9]*: .*dimension' "" -- "$DESIGNER" solve-cbf "$W/huge_con.cbf"
check cbf_dev_zero 2 '^/dev/zero:0: .*not a regular file' "" -- "$DESIGNER" solve-cbf /dev/zero
check cbf_directory 2 'dir:0: is a directory' "" -- "$DESIGNER" solve-cbf "$W/dir"
TIMEOUT=20 check cbf_fifo_no_writer 2 'fifo:0: .*FIFO' "" -- "$DESIGNER" solve-cbf "$W/fifo"
# An unbounded problem whose one equality row is written three times (rank-deficient A): it said
# "solved", objective 1, dual objective 2. Now: status dual_infeasible, exit 3 (a numerical outcome).
printf 'VER\n3\nOBJSENSE\nMIN\nVAR\n2 1\nF 2\nCON\n3 1\nL= 3\nOBJACOORD\n1\n0 -1\nACOORD\n6\n0 0 1\n0 1 -1\n1 0 1\n1 1 -1\n2 0 1\n2 1 -1\n' >"$W/rank3.cbf"
check cbf_rank_deficient_unbounded 3 '^$' "" -- bash -c "'$DESIGNER' solve-cbf '$W/rank3.cbf' >'$W/rank3.out'; rc=\$?
  grep -q '^status *dual_infeasible' '$W/rank3.out' || { echo 'status is not dual_infeasible' >&2; exit 9; }; exit \$rc"

# ---- filter.json for designer report
"$DESIGNER" design --plant "$D/plant.csv" --controller "$D/controller.csv" --errors "$D/errors.csv" --axis x \
  --config "$D/design.yaml" --report none --out "$W/good.json" 2>/dev/null
jq_edit() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); exec(sys.argv[2]); print(json.dumps(d, indent=2))" "$W/good.json" "$1"; }
python_raw() { /usr/bin/python3 -c "import sys; s=open(sys.argv[1]).read(); exec(sys.argv[2]); sys.stdout.write(s)" "$W/good.json" "$1"; }
python_raw 's = s.replace("\"rho\": ", "\"rho\": 1e400, \"rho_was\": ", 1)' >"$W/f_rho_1e400.json"
python_raw 's = s + "garbage\n"' >"$W/f_trailing.json"
python_raw 's = s.replace("{", "{\n  \"rho\": 0.5,", 1)' >"$W/f_dup.json"
jq_edit 'd["rho"] = -5' >"$W/f_rho_neg.json"
jq_edit 'd["eta"] = 1e300' >"$W/f_eta_huge.json"
jq_edit 'd["omega_rad_s"] = 0.0' >"$W/f_omega_zero.json"
# filter.json's cascade (issue 20, designer/io/filter_cascade.h): a "lag" kind, a first section that
# is not the single filter, a second lead/lag
jq_edit 'd["cascade"] = {"x": [{"kind": "peak", "omega_rad_s": d["omega_rad_s"], "rho": d["rho"], "eta": d["eta"]}, {"kind": "lag", "w_z_rad_s": 300, "w_p_rad_s": 200}]}' >"$W/f_cascade_lag.json"
jq_edit 'd["cascade"] = {"x": [{"kind": "peak", "omega_rad_s": d["omega_rad_s"] * 1.1, "rho": d["rho"], "eta": d["eta"]}]}' >"$W/f_cascade_first.json"
jq_edit 'd["cascade"] = {"x": [{"kind": "peak", "omega_rad_s": d["omega_rad_s"], "rho": d["rho"], "eta": d["eta"]}, {"kind": "lead", "w_z_rad_s": 100, "w_p_rad_s": 200}, {"kind": "lead", "w_z_rad_s": 100, "w_p_rad_s": 200}]}' >"$W/f_cascade_two_leads.json"
REP=("$DESIGNER" report --plant "$D/plant.csv" --controller "$D/controller.csv" --errors "$D/errors.csv")
check report_good 0 '^$' "" -- "${REP[@]}" --filter "$W/good.json" --out "$W/good.html"
check report_rho_1e400 2 'f_rho_1e400\.json:[1-9][0-9]*: .*1e400' "$W/r.html" -- "${REP[@]}" --filter "$W/f_rho_1e400.json" --out "$W/r.html"
check report_trailing_garbage 2 'f_trailing\.json:[1-9][0-9]*: .*' "$W/r.html" -- "${REP[@]}" --filter "$W/f_trailing.json" --out "$W/r.html"
check report_duplicate_key 2 'f_dup\.json:[0-9]+: .*duplicate key .rho.' "$W/r.html" -- "${REP[@]}" --filter "$W/f_dup.json" --out "$W/r.html"
check report_rho_-5 2 'f_rho_neg\.json:[0-9]+: .*rho' "$W/r.html" -- "${REP[@]}" --filter "$W/f_rho_neg.json" --out "$W/r.html"
check report_eta_1e300 2 'f_eta_huge\.json:[0-9]+: .*eta' "$W/r.html" -- "${REP[@]}" --filter "$W/f_eta_huge.json" --out "$W/r.html"
check report_omega_0 2 'f_omega_zero\.json:[0-9]+: .*omega' "$W/r.html" -- "${REP[@]}" --filter "$W/f_omega_zero.json" --out "$W/r.html"
check report_cascade_lag_kind 2 'f_cascade_lag\.json:0: cascade\.x\[1\]: kind .lag. is written "lead"' "$W/r.html" -- "${REP[@]}" --filter "$W/f_cascade_lag.json" --out "$W/r.html"
check report_cascade_first_section 2 'f_cascade_first\.json:0: cascade\.x\[0\]: is not the file.s single filter' "$W/r.html" -- "${REP[@]}" --filter "$W/f_cascade_first.json" --out "$W/r.html"
check report_cascade_two_leads 2 'f_cascade_two_leads\.json:0: cascade\.x: 2 lead/lag sections, at most 1' "$W/r.html" -- "${REP[@]}" --filter "$W/f_cascade_two_leads.json" --out "$W/r.html"
check report_filter_dev_zero 2 '^/dev/zero:0: .*not a regular file' "$W/r.html" -- "${REP[@]}" --filter /dev/zero --out "$W/r.html"
check report_out_dev_null 2 '/dev/null:0: --out: cannot write here: exists and is not a regular file' "" -- "${REP[@]}" --filter "$W/good.json" --out /dev/null
check report_out_is_filter 2 'good\.json:0: --out: is the --filter input' "" -- "${REP[@]}" --filter "$W/good.json" --out "$W/good.json"
check report_out_is_plant 2 'plant\.csv:0: --out: is the --plant input' "" -- "${REP[@]}" --filter "$W/good.json" --out "$D/plant.csv"

# ---- scenario YAML (stage_sim export)
SC=$SRC/scenarios/paper_x_axis.yaml
EXP=("$STAGE_SIM" export --quiet)
{ cat "$SC"; printf -- '---\nseed: 1\n'; } >"$W/sc_two_docs.yaml"
{ printf 'seed: 1\ncontrol_rate_hz: 10000\nscan: '; for _ in $(seq 3000); do printf '{a: '; done; echo; } >"$W/sc_deep.yaml"
printf 'seed: 1\ncontrol_rate_hz: 10000\nrecord_rate_hz: 3000\n' >"$W/sc_cross.yaml"
printf 'seed: 1\ncontrol_rate_hz: 1000000\nrecord_rate_hz: 1000000\nidentification:\n  f_hi_hz: 400000\n  period_s: 600\n' >"$W/sc_oversized_id.yaml"
printf 'seed: 1\ncontrol_rate_hz: 1000000\nrecord_rate_hz: 1000000\nscan:\n  regions: 64\n  region_duration_s: 3600\n' >"$W/sc_oversized_scan.yaml"
check scenario_dev_zero 2 '/dev/zero:0: .*not a regular file' "$W/exp" -- "${EXP[@]}" --scenario /dev/zero --out "$W/exp"
check scenario_directory 2 'dir:0: is a directory' "$W/exp" -- "${EXP[@]}" --scenario "$W/dir" --out "$W/exp"
TIMEOUT=20 check scenario_fifo_no_writer 2 'fifo:0: .*FIFO' "$W/exp" -- "${EXP[@]}" --scenario "$W/fifo" --out "$W/exp"
check scenario_second_document 2 'sc_two_docs\.yaml:[1-9][0-9]*: .*second YAML document' "$W/exp" -- "${EXP[@]}" --scenario "$W/sc_two_docs.yaml" --out "$W/exp"
TIMEOUT=10 check scenario_leading_comma 2 'comma\.yaml:1: YAML syntax error' "$W/exp" -- "${EXP[@]}" --scenario "$W/comma.yaml" --out "$W/exp"
check scenario_deep_nesting 2 'sc_deep\.yaml:[0-9]+: .*nest' "$W/exp" -- "${EXP[@]}" --scenario "$W/sc_deep.yaml" --out "$W/exp"
check scenario_cross_field_line 2 'sc_cross\.yaml:3: .*record_rate_hz' "$W/exp" -- "${EXP[@]}" --scenario "$W/sc_cross.yaml" --out "$W/exp"
TIMEOUT=10 check scenario_oversized_identification 2 'sc_oversized_id\.yaml:[1-9][0-9]*: .*period_s' "$W/exp" -- "${EXP[@]}" --scenario "$W/sc_oversized_id.yaml" --out "$W/exp"
TIMEOUT=10 check scenario_oversized_scan 2 'sc_oversized_scan\.yaml:[1-9][0-9]*: .*scan' "$W/exp" -- "${EXP[@]}" --scenario "$W/sc_oversized_scan.yaml" --out "$W/exp"
TIMEOUT=5 check export_out_proc 2 '/proc/x' "/proc/x" -- "${EXP[@]}" --scenario "$SC" --out /proc/x
TIMEOUT=5 check export_out_is_file 2 'exists and is not a directory' "" -- "${EXP[@]}" --scenario "$SC" --out "$SC"

# ---- twin run: every caller's mistake is found before a process starts: exit 2, one line, and no run
# folder (runs/ in the working directory, or the --run-dir) is left behind. The launcher's checks:
# LauncherOptions::validate() (monitor/launcher/launcher.cpp).
RUN=("$TWIN" run)
# A build without Fast DDS (ctest build_without_fastdds) has no twin: CMake says so, and only then are
# these cases skipped (counted); a twin missing from a DDS build fails them (exit 127).
skipped_twin=0
check_twin() {
  if [[ ${SCANTWIN_HOSTILE_WITHOUT_TWIN:-0} == 1 ]]; then skipped_twin=$((skipped_twin + 1)); return; fi
  check "$@"
}
RUNS=$W/case/runs  # the default run folder of a run started in the case's directory
printf 'seed: [1\n' >"$W/sc_malformed.yaml"
printf 'gm_db: x\n' >"$W/dc_bad.yaml"
touch "$W/a_file"
mkdir -p "$W/taken" && touch "$W/taken/commands.txt"
check_twin twin_speed_foo 2 "^twin run: --speed: expected 'max' or a number > 0, got 'foo'" "$RUNS" -- "${RUN[@]}" "$SC" --speed foo
check_twin twin_speed_negative 2 '^twin run: --speed: .*-1' "$RUNS" -- "${RUN[@]}" "$SC" --speed -1
check_twin twin_speed_nan 2 '^twin run: --speed: .*nan' "$RUNS" -- "${RUN[@]}" "$SC" --speed nan
check_twin twin_speed_inf 2 '^twin run: --speed: .*inf' "$RUNS" -- "${RUN[@]}" "$SC" --speed inf
check_twin twin_malformed_scenario 2 '^twin run: .*sc_malformed\.yaml:2: YAML syntax error' "$RUNS" -- "${RUN[@]}" "$W/sc_malformed.yaml"
check_twin twin_scenario_cross_field 2 '^twin run: .*sc_cross\.yaml:3: .*record_rate_hz' "$RUNS" -- "${RUN[@]}" "$W/sc_cross.yaml"
check_twin twin_scenario_second_document 2 'sc_two_docs\.yaml:[1-9][0-9]*: a second YAML document' "$RUNS" -- "${RUN[@]}" "$W/sc_two_docs.yaml"
check_twin twin_scenario_missing 2 '^twin run: .*nope\.yaml:0: cannot open' "$RUNS" -- "${RUN[@]}" "$W/nope.yaml"
check_twin twin_scenario_directory 2 '^twin run: .*dir:0: is a directory' "$RUNS" -- "${RUN[@]}" "$W/dir"
check_twin twin_scenario_dev_zero 2 '^twin run: /dev/zero:0: .*not a regular file' "$RUNS" -- "${RUN[@]}" /dev/zero
TIMEOUT=20 check_twin twin_scenario_fifo_no_writer 2 '^twin run: .*fifo:0: .*FIFO' "$RUNS" -- "${RUN[@]}" "$W/fifo"
check_twin twin_bad_design_config 2 'dc_bad\.yaml:1: .*gm_db' "$RUNS" -- "${RUN[@]}" "$SC" --design-config "$W/dc_bad.yaml"
# Without --design-config the scenario's own design: block configures the designer: checked before any process starts.
{ cat "$SC"; printf 'design:\n  gm_db: x\n'; } >"$W/sc_bad_design.yaml"
check_twin twin_scenario_bad_design_block 2 "^twin run: .*sc_bad_design\.yaml \(design: block from line [0-9]+\):1: key 'gm_db'" "$RUNS" -- "${RUN[@]}" "$W/sc_bad_design.yaml"
check_twin twin_design_config_missing 2 'nope\.yaml:0: cannot open' "$RUNS" -- "${RUN[@]}" "$SC" --design-config "$W/nope.yaml"
check_twin twin_design_config_dev_zero 2 '^/dev/zero:0: .*not a regular file' "$RUNS" -- "${RUN[@]}" "$SC" --design-config /dev/zero
check_twin twin_run_dir_is_a_file 2 '^twin run: --run-dir .*a_file: exists and is not a directory' "$RUNS" -- "${RUN[@]}" "$SC" --run-dir "$W/a_file"
check_twin twin_run_dir_holds_a_run 2 '^twin run: --run-dir .*taken: holds a run already' "$RUNS" -- "${RUN[@]}" "$SC" --run-dir "$W/taken"
check_twin twin_run_dir_proc 2 '^twin run: --run-dir /proc/x: cannot create' "/proc/x" -- "${RUN[@]}" "$SC" --run-dir /proc/x
check_twin twin_scans_0 2 '^twin run: --scans must be >= 1' "$RUNS" -- "${RUN[@]}" "$SC" --scans 0
check_twin twin_scans_foo 2 '^twin: .*--scans = foo' "$RUNS" -- "${RUN[@]}" "$SC" --scans foo
check_twin twin_after_filter_above_scans 2 '^twin run: --after-filter must be in 0..--scans' "$RUNS" -- "${RUN[@]}" "$SC" --scans 3 --after-filter 5
check_twin twin_timeout_0 2 '^twin run: --timeout must be in' "$RUNS" -- "${RUN[@]}" "$SC" --timeout 0
# "%.0f" gave the monitor "--timeout 0" (= never) for 0.4 s; inf and nan were accepted.
check_twin twin_timeout_0.4 2 '^twin run: --timeout must be in' "$RUNS" -- "${RUN[@]}" "$SC" --timeout 0.4
check_twin twin_timeout_inf 2 '^twin run: --timeout must be in' "$RUNS" -- "${RUN[@]}" "$SC" --timeout inf
check_twin twin_grace_inf 2 '^twin run: --grace must be in' "$RUNS" -- "${RUN[@]}" "$SC" --grace inf
check_twin twin_expect_improvement_nan 2 '^twin run: --expect-improvement must be in' "$RUNS" -- "${RUN[@]}" "$SC" --expect-improvement nan
check_twin twin_expect_prediction_negative 2 '^twin run: --expect-prediction must be in' "$RUNS" -- "${RUN[@]}" "$SC" --expect-prediction -1
check_twin twin_expect_omega_0 2 '^twin run: --expect-omega must be in' "$RUNS" -- "${RUN[@]}" "$SC" --expect-omega 0
check_twin twin_domain_999 2 '^twin run: --domain must be in 0..232' "$RUNS" -- "${RUN[@]}" "$SC" --domain 999
check_twin twin_max_restarts_negative 2 '^twin run: --max-restarts must be in' "$RUNS" -- "${RUN[@]}" "$SC" --max-restarts -1
check_twin twin_restart_backoff_nan 2 '^twin run: --restart-backoff must be in' "$RUNS" -- "${RUN[@]}" "$SC" --restart-backoff nan
check_twin twin_security_missing 2 '^twin run: --security .*ca\.pem missing' "$RUNS" -- "${RUN[@]}" "$SC" --security "$W/nope"
check_twin twin_security_and_insecure 2 '^twin run: --security and --insecure exclude each other' "$RUNS" -- "${RUN[@]}" "$SC" --security "$W/dir" --insecure
check_twin twin_stage_sim_missing 2 "^twin run: executable '/nonexistent' not found" "$RUNS" -- "${RUN[@]}" "$SC" --stage-sim /nonexistent
check_twin twin_extra_readers_negative 2 '^twin run: --extra-readers must be in 0..64, got -1' "$RUNS" -- "${RUN[@]}" "$SC" --extra-readers -1
check_twin twin_unknown_flag 2 '^twin: The following argument was not expected: --bogus' "$RUNS" -- "${RUN[@]}" "$SC" --bogus

# ---- a write cut by the file size limit (SIGXFSZ): exit 2, nothing left behind
check design_file_size_limit 2 'out\.json:0: .*' "$OUT" -- bash -c "ulimit -f 1; exec \"\$@\"" _ "${DES[@]}" "${GOOD[@]}" --out "$OUT"
TIMEOUT=120 check export_file_size_limit 2 'exp.*' "$W/exp" -- bash -c "ulimit -f 100; exec \"\$@\"" _ "${EXP[@]}" --scenario "$SC" --out "$W/exp"

echo "hostile inputs: $pass passed, $fail failed"
[[ $skipped_twin == 0 ]] || echo "hostile inputs: $skipped_twin twin run cases skipped (no twin in a build without Fast DDS)"
[[ $fail == 0 ]] || { printf 'failed: %s\n' "${failed[*]}"; exit 1; }
