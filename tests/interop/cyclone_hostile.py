#!/usr/bin/env python3
"""A Cyclone DDS participant among the hostile peers (issue 18): cyclone_attacker.c publishes filter
sets (EMPTY and plausible, design ids 500+, 'designer') and error chunks throughout a `twin run` of
the default scenario.

1. Secure run (the default), the attacker writing the run's own run id: it has no credentials, so no
   process of the run matches it (0 readers), the twin accepts only the designer's set 1, nobody even
   has a sample of it to reject, and the scenario's expectations hold (exit 0).
2. Control, `--insecure` run, the attacker writing another run's id: every reader of the run matches
   it (3 on filters, 2 on errors), so its samples do arrive, and each is dropped and counted for its
   run id; the twin still accepts only set 1 and the expectations hold. (With the run's own id an
   insecure twin would accept its sets: tests/monitor/launcher, TheSameAttackIsAcceptedByAnInsecureRun.)

    cyclone_hostile.py --twin T --attacker A --scenario Y --work DIR --cyclone-config XML
Prints "attack '<name>': <n> samples accepted" per run; exit 0 if every check holds, else 1.
"""
import argparse
import json
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import time

from cyclone_interop import check, failures  # one tally of checks for both interop drivers


def accepted_ids(report):
    return [e["design_id"] for e in report["events"] if e["process"] == "stage_sim" and e["event"] == "filter_accepted"]


def run_under_attack(o, work, domain, run_id, attacker_run_id, insecure):
    work.mkdir(parents=True)
    env = dict(os.environ, CYCLONEDDS_URI="file://" + str(pathlib.Path(o.cyclone_config).resolve()))
    log = open(work / "attacker.log", "w")
    att = subprocess.Popen([o.attacker, str(domain), str(attacker_run_id)], env=env, stdout=log, stderr=subprocess.STDOUT)
    twin = pathlib.Path(o.twin)
    exes = twin.parent.parent
    args = [str(twin), "run", o.scenario, "--domain", str(domain), "--run-id", str(run_id), "--run-dir", str(work / "run"),
            "--stage-sim", str(exes / "stage_sim" / "stage_sim"), "--designer", str(exes / "designer" / "designer"),
            "--monitor", str(exes / "monitor" / "monitor")]
    if insecure:
        args.append("--insecure")
    p = subprocess.run(args, capture_output=True, text=True, timeout=600)
    att.send_signal(signal.SIGTERM)
    att.wait(timeout=30)
    log.close()
    out = (work / "attacker.log").read_text()
    check(att.returncode == 0, "the Cyclone attacker ran and exited cleanly: %s" % out.strip())
    if not check(p.returncode == 0, "twin run (%s) exit 0, its expectations held (got %d)" %
                 ("insecure" if insecure else "secure", p.returncode)):
        print(p.stdout[-3000:], p.stderr[-3000:])
        return None, None
    m = re.search(r"cyclone attack: (\d+) filter sets, (\d+) error chunks written, (\d+) filter readers, (\d+) error readers", out)
    if not check(m is not None, "the attacker's tally line"):
        return None, None
    report = json.loads((work / "run" / "report" / "report.json").read_text())
    summary = (work / "run" / "summary.txt").read_text()
    tally = dict(sets=int(m[1]), chunks=int(m[2]), filter_readers=int(m[3]), error_readers=int(m[4]))
    check(tally["sets"] > 100 and tally["chunks"] > 100, "it published throughout the run (%d sets, %d chunks)" % (tally["sets"], tally["chunks"]))
    ids = accepted_ids(report)
    check(ids == [1], "the twin accepted exactly the designer's set (accepted design ids %s)" % ids)
    foreign = [f for f in report.get("filters", []) if f.get("design_id", 0) >= 500]
    check(not foreign, "no set of the attacker reached the monitor's record")
    print("attack 'Cyclone DDS participant, %s run': %d samples accepted" %
          ("insecure (another run id)" if insecure else "secure", len([i for i in ids if i >= 500]) + len(foreign)))
    return tally, (report, summary)


def main():
    ap = argparse.ArgumentParser()
    for a in ("--twin", "--attacker", "--scenario", "--work", "--cyclone-config"):
        ap.add_argument(a, required=True)
    o = ap.parse_args()
    work = pathlib.Path(o.work)
    shutil.rmtree(work, ignore_errors=True)
    domain = 160 + (os.getpid() + 30) % 60  # a private domain (not the bit-exact test's)

    # (name, run id, attacker's run id, --insecure, readers it must match (filters, errors), a sample of it arrives)
    cases = [("secure", 1830, 1830, False, (0, 0), False),
             ("control: insecure", 1831, 1832, True, (3, 2), True)]
    for name, run_id, attacker_id, insecure, readers, arrives in cases:
        tally, got = run_under_attack(o, work / name.split()[-1], domain, run_id, attacker_id, insecure)
        if tally is None:
            continue
        report, summary = got
        rs = report["rejected_samples"]
        check((tally["filter_readers"], tally["error_readers"]) == readers,
              "%s: readers of the run that matched the Cyclone writers (filters, errors) %s, expected %s" %
              (name, (tally["filter_readers"], tally["error_readers"]), readers))
        if arrives:
            check(rs.get("filters", 0) > 0 and rs.get("errors", 0) > 0, "%s: the monitor dropped and counted its samples (%s)" % (name, rs))
            check("sample of run %d, this run is %d" % (attacker_id, run_id) in summary, "%s: the summary names the foreign run id" % name)
        else:
            check(all(n == 0 for n in rs.values()), "%s: no sample of it even arrived to be rejected (%s)" % (name, rs))
            check("DDS-Security on" in summary, "%s: the summary says DDS-Security on" % name)
        time.sleep(1.0)
    print("%d checks failed" % len(failures) if failures else "all checks hold")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
