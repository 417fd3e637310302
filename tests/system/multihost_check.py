#!/usr/bin/python3
"""The result checks of a multi-host run (tests/system/multihost_run.sh), on the monitor's
report.json, against the single-host run's key figures in scenarios/golden/<scenario>.json (what
`twin regress` compares a one-host run of the same scenario with, same tolerances), and the
launcher's acceptance expectations (monitor/launcher/launcher.cpp: x RMS lower by >= 15 %, within
10 % of the eq. 29 prediction).

Usage: multihost_check.py REPORT_JSON GOLDEN_JSON MIN_SCANS
Prints one line per check ("PASS ..." / "FAIL ..."); exit 0 when all pass, 1 otherwise, 2 when a
file cannot be read.
"""
import json
import math
import sys


def main():
    if len(sys.argv) != 4:
        print("usage: multihost_check.py REPORT_JSON GOLDEN_JSON MIN_SCANS", file=sys.stderr)
        return 2
    try:
        with open(sys.argv[1]) as f:
            report = json.load(f)
        with open(sys.argv[2]) as f:
            golden = json.load(f)
        min_scans = int(sys.argv[3])
    except (OSError, ValueError) as e:
        print(f"multihost_check.py: {e}", file=sys.stderr)
        return 2
    results = []

    def check(ok, text):
        results.append(bool(ok))
        print(("PASS " if ok else "FAIL ") + text)

    # Every scan seen: consecutive ids from 1, all of the same length, nothing dropped or lost.
    scans = report.get("scans", [])
    ids = [s.get("scan_id") for s in scans]
    check(len(scans) >= min_scans and ids == list(range(1, len(scans) + 1)),
          f"scans seen: {ids} (>= {min_scans}, consecutive from 1)")
    samples = {s.get("samples") for s in scans}
    check(len(samples) == 1 and min(samples, default=0) > 0, f"every scan complete: samples per scan {sorted(samples)}")
    stream = report.get("stream", {})
    check(stream.get("sequence_gaps") == 0 and stream.get("reader_lost_samples") == 0 and
          stream.get("dropped_scans") == 0,
          f"no lost error chunks: {stream.get('sequence_gaps')} sequence gaps, "
          f"{stream.get('reader_lost_samples')} lost samples, {stream.get('dropped_scans')} dropped scans")
    check(not report.get("lost_scans") and not report.get("incomplete") and report.get("complete") is True
          and report.get("timed_out") is False,
          f"report complete: lost_scans {report.get('lost_scans')}, incomplete {report.get('incomplete')}")
    rejected = report.get("rejected_samples", {})
    check(rejected and all(v == 0 for v in rejected.values()), f"no received sample rejected: {rejected}")

    # The filter change and its figures (as monitor/regress/expectations.cpp facts_from_report).
    change = next((c for c in report.get("changes", [])
                   if c.get("from_design") == 0 and c.get("to_design", 0) != 0), None)
    check(change is not None, "a designed filter set was applied by the twin" +
          (f" (design {change['to_design']})" if change else ""))
    if change is None:
        return 1
    design = change["to_design"]
    fs = next((f for f in report.get("filters", []) if f.get("design_id") == design), None)
    x = fs["axes"]["x"] if fs else {}
    filter_hz = x["filters"][0]["omega_rad_s"] / (2 * math.pi) if x.get("filters") else None
    predicted = x.get("predicted_rms", {}).get("with")
    figures = {"x_before": change["rms_before"]["x"], "x_after": change["rms_after"]["x"],
               "filter_hz": filter_hz, "predicted_x_with": predicted}
    for name, value in figures.items():
        if name not in golden:
            continue
        ref, tol = golden[name]["value"], golden[name]["tolerance"]
        ok = value is not None and abs(value - ref) <= tol * ref
        check(ok, f"{name} {value} vs single-host golden {ref} +- {100 * tol:.1f} %")
    before, after = figures["x_before"], figures["x_after"]
    check(after <= 0.85 * before, f"x RMS lower by >= 15 %: {before:.4f} -> {after:.4f} count "
          f"({100 * (after / before - 1):+.1f} %)")
    check(predicted is not None and abs(after - predicted) <= 0.10 * predicted,
          f"x RMS after {after:.4f} within 10 % of the eq. 29 prediction {predicted}")
    return 0 if all(results) else 1


if __name__ == "__main__":
    sys.exit(main())
