#!/usr/bin/env python3
"""A Cyclone DDS C subscriber (cyclone_subscriber.c) reads a `twin run`: the FRF, the error stream and
the filter set it received must equal the run's files bit for bit, every sample must be XCDR1, and the
run's run.mat must equal its CSVs (read back with h5py, an independent reader).

    cyclone_interop.py --twin T --subscriber S --scenario Y --work DIR --cyclone-config XML
Exit 0 if everything holds; otherwise one line per failed check and exit 1.
"""
import argparse
import csv
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import numpy as np

import scantwin

failures = []


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what)
    if not ok:
        failures.append(what)
    return ok


def read_frf(path):
    lines = path.read_text().splitlines()
    frfs = []
    i = 0
    while i < len(lines):
        frf_id, measured, source, K = lines[i].split()
        rows = np.array([[float.fromhex(x) for x in l.split()] for l in lines[i + 1:i + 1 + int(K)]])
        frfs.append((int(frf_id), rows))
        i += 1 + int(K)
    return frfs


def read_chunks(path):
    chunks = []
    lines = path.read_text().splitlines()
    for head, data in zip(lines[0::2], lines[1::2]):
        h = head.split()
        scan, region, regions, first, total, design = (int(x) for x in h[:6])
        v = np.array([float.fromhex(x) for x in data.split()]).reshape(-1, 6)
        chunks.append(dict(scan=scan, region=region, regions=regions, first=first, total=total, design=design,
                           period=float.fromhex(h[6]), e=v))
    return chunks


def read_filter_sets(path):
    lines = path.read_text().splitlines()
    sets = {}
    for i in range(0, len(lines), 7):
        design_id, designer, frf_id, based_on = lines[i].split()
        axes = []
        for l in lines[i + 1:i + 7]:
            f = l.split()
            n = int(f[3])
            m = int(f[4 + 3 * n])  # the cascade stages after the filters: alpha, sections
            st = f[5 + 3 * n:]
            axes.append(dict(alpha=float.fromhex(f[0]), without=float.fromhex(f[1]), with_=float.fromhex(f[2]),
                             filters=[tuple(float.fromhex(x) for x in f[4 + 3 * j:7 + 3 * j]) for j in range(n)],
                             stages=[(float.fromhex(st[2 * j]), int(st[2 * j + 1])) for j in range(m)]))
        sets[int(design_id)] = axes
    return sets


def scan_regions(chunks, scan):
    """The scan's regions assembled from its chunks: {region: (n, 6)}; every sample exactly once."""
    out = {}
    for c in chunks:
        if c["scan"] != scan:
            continue
        r = out.setdefault(c["region"], (np.full((c["total"], 6), np.nan), np.zeros(c["total"], int)))
        r[0][c["first"]:c["first"] + len(c["e"])] = c["e"]
        r[1][c["first"]:c["first"] + len(c["e"])] += 1
    for reg, (e, seen) in out.items():
        check(np.all(seen == 1), "scan %d region %d: every sample received exactly once over Cyclone" % (scan, reg))
    return {reg: e for reg, (e, _) in out.items()}


def compare_errors(chunks, csv_path):
    rec = scantwin.read_errors_csv(csv_path)
    scan = int(rec.metadata["scan_id"])
    got = scan_regions(chunks, scan)
    check(sorted(got) == [r.region for r in rec.regions], "%s: scan %d has the same regions" % (csv_path.name, scan))
    for r in rec.regions:
        if r.region in got:
            check(np.array_equal(got[r.region], r.e),
                  "%s: scan %d region %d: %d x 6 samples bit-exact" % (csv_path.name, scan, r.region, len(r.e)))
    return rec


def compare_run_mat(run, report):
    m = scantwin.load_mat(run / "run.mat")
    plant = scantwin.read_plant_csv(report / "plant.csv")
    check(np.array_equal(np.moveaxis(m["P"], 2, 0), plant.values) and np.array_equal(m["freq_hz"].ravel(), plant.freq_hz),
          "run.mat: P (6 x 6 x N) and freq_hz equal plant.csv")
    ctrl = scantwin.read_controller_csv(report / "controller.csv")
    check(np.array_equal(m["C"].T, ctrl.values), "run.mat: C (6 x N) equals controller.csv")
    for which in ("errors_before", "errors_after"):
        rec = scantwin.read_errors_csv(report / (which + ".csv"))
        check(np.array_equal(m[which]["e"], np.vstack(rec.arrays)) and
              m[which]["metadata"]["scan_id"] == rec.metadata["scan_id"], "run.mat: %s equals %s.csv" % (which, which))
    for var, name in (("filters", "filters.csv"), ("rms", "rms_scans.csv"), ("events", "events.csv")):
        with open(report / name) as f:
            rows = list(csv.DictReader(l for l in f if not l.startswith("#")))
        ok = len(rows) > 0
        for col in rows[0].keys() if rows else []:
            v = m[var][col]
            if isinstance(v, list):
                ok = ok and v == [r[col] for r in rows]
            else:
                # an empty field (a peak's w_z in filters.csv) is NaN in run.mat
                ok = ok and np.array_equal(v.ravel(), [float(r[col]) if r[col] != "" else np.nan for r in rows],
                                           equal_nan=True)
        check(ok, "run.mat: %s equals %s (%d rows, every column)" % (var, name, len(rows)))
    fj = json.loads((report / "filter.json").read_text())
    check(m["filter"]["omega_rad_s"].item() == fj["omega_rad_s"] and m["filter"]["alpha"].item() == fj["alpha"],
          "run.mat: filter equals filter.json")


def main():
    ap = argparse.ArgumentParser()
    for a in ("--twin", "--subscriber", "--scenario", "--work", "--cyclone-config"):
        ap.add_argument(a, required=True)
    o = ap.parse_args()
    work = pathlib.Path(o.work)
    shutil.rmtree(work, ignore_errors=True)
    (work / "cyclone").mkdir(parents=True)
    domain = 160 + os.getpid() % 60  # a private domain (ids up to 232 fit the RTPS port mapping)
    env = dict(os.environ, CYCLONEDDS_URI="file://" + str(pathlib.Path(o.cyclone_config).resolve()))
    sub = subprocess.Popen([o.subscriber, str(domain), str(work / "cyclone")], env=env,
                           stdout=open(work / "subscriber.log", "w"), stderr=subprocess.STDOUT)
    t0 = time.time()
    while not (work / "cyclone" / "ready").exists():
        if sub.poll() is not None or time.time() - t0 > 20:
            print("FAILED  the Cyclone subscriber did not start:", (work / "subscriber.log").read_text())
            return 1
        time.sleep(0.05)
    twin = pathlib.Path(o.twin)
    exes = twin.parent.parent
    args = [str(twin), "run", o.scenario, "--domain", str(domain), "--run-dir", str(work / "twin"),
            "--stage-sim", str(exes / "stage_sim" / "stage_sim"), "--designer", str(exes / "designer" / "designer"),
            "--monitor", str(exes / "monitor" / "monitor"), "--scans", "3", "--after-filter", "1",
            "--no-expectations", "--grace", "20",
            # The error stream is VOLATILE and the Cyclone participant's discovery is its own: the twin
            # waits before scan 1 for this third reader too (--extra-readers 1), not only for the
            # designer's and the monitor's. Relying on the identification experiment's duration did not
            # hold: it runs unpaced (~2 s), and 1 run in ~10 lost the start of scan 1 over Cyclone.
            "--extra-readers", "1",
            # 4x real time, not as fast as it goes: the Cyclone reader matches the writer on its side
            # a moment after the writer matched it.
            "--speed", "4"]
    help_text = subprocess.run([str(twin), "run", "--help"], capture_output=True, text=True).stdout
    if "--insecure" in help_text:  # once DDS-Security lands, the unsecured run is an explicit opt-out
        args.append("--insecure")
    p = subprocess.run(args, capture_output=True, text=True, timeout=600)
    time.sleep(1.0)  # the last chunks in flight
    sub.send_signal(signal.SIGTERM)
    sub.wait(timeout=30)
    if not check(p.returncode == 0, "twin run exit 0 (got %d)" % p.returncode):
        print(p.stdout[-3000:], p.stderr[-3000:])
        return 1
    check(sub.returncode == 0, "the Cyclone subscriber exited cleanly (%s)" % (work / "subscriber.log").read_text().strip())
    run, cy, report = work / "twin", work / "cyclone", work / "twin" / "report"

    enc = {l.split()[0]: l.split() for l in (cy / "encodings.txt").read_text().splitlines()}
    for topic in ("scantwin/frf", "scantwin/errors", "scantwin/filters"):
        e = enc[topic]
        check(int(e[1]) > 0 and int(e[3]) == int(e[1]) and int(e[5]) == 0,
              "%s: %s samples, every one XCDR1 (CDR_LE, first 0x%s)" % (topic, e[1], e[7][2:]))

    frfs = read_frf(cy / "frf.txt")
    plant = scantwin.read_plant_csv(report / "plant.csv")
    ctrl = scantwin.read_controller_csv(report / "controller.csv")
    if check(len(frfs) >= 1, "FRF received over Cyclone"):
        rows = frfs[-1][1]
        P = (rows[:, 1:37] + 1j * rows[:, 37:73]).reshape(-1, 6, 6)
        C = rows[:, 73:79] + 1j * rows[:, 79:85]
        check(np.array_equal(rows[:, 0], plant.freq_hz), "FRF: %d frequency points bit-exact" % len(rows))
        check(np.array_equal(P, plant.values), "FRF: P (N x 6 x 6) bit-exact with plant.csv")
        check(np.array_equal(C, ctrl.values), "FRF: C (N x 6) bit-exact with controller.csv")

    chunks = read_chunks(cy / "errors.txt")
    check(len(chunks) > 0, "%d error chunks received over Cyclone" % len(chunks))
    compare_errors(chunks, report / "errors_before.csv")
    compare_errors(chunks, report / "errors_after.csv")
    report_json = json.loads((report / "report.json").read_text())
    monitored = [sc["scan_id"] for sc in report_json["scans"]]
    check(len(monitored) >= 3 and set(monitored) <= {c["scan"] for c in chunks},
          "every scan the monitor completed (%s) arrived over Cyclone" % monitored)
    for scan in monitored:
        regions_in_scan = {c["regions"] for c in chunks if c["scan"] == scan}
        got = scan_regions(chunks, scan)
        check(len(regions_in_scan) == 1 and sorted(got) == list(range(1, regions_in_scan.pop() + 1)),
              "scan %d: all its regions complete over Cyclone" % scan)

    sets = read_filter_sets(cy / "filters.txt")
    fj = json.loads((report / "filter.json").read_text())
    got = sets.get(fj["design_id"])
    if check(got is not None, "filter set %d received over Cyclone" % fj["design_id"]):
        ax = scantwin.AXES.index(fj["axis"])
        check(got[ax]["filters"] == [(fj["omega_rad_s"], fj["rho"], fj["eta"])] and got[ax]["alpha"] == fj["alpha"],
              "filter set: omega, rho, eta, alpha of axis %s bit-exact with filter.json" % fj["axis"])
        check(all(got[i]["without"] == fj["predicted_rms"][a]["without"] and
                  got[i]["with_"] == fj["predicted_rms"][a]["with"] for i, a in enumerate(scantwin.AXES)),
              "filter set: eq. 29 predictions of the six axes bit-exact with filter.json")
    # alpha per cascade stage of every set and axis, bit-exact with the monitor's report.json (Fast DDS).
    for fs in report_json["filters"]:
        cy_set = sets.get(fs["design_id"])
        if check(cy_set is not None, "filter set %d of report.json received over Cyclone" % fs["design_id"]):
            want = [[(s["alpha"], s["sections"]) for s in fs["axes"][a].get("alpha_stages", [])] for a in scantwin.AXES]
            check([ax["stages"] for ax in cy_set] == want,
                  "filter set %d: alpha per cascade stage of the six axes bit-exact with report.json" % fs["design_id"])

    check((run / "run.mat").is_file(), "twin run wrote run.mat")
    if (run / "run.mat").is_file():
        compare_run_mat(run, report)
    print("%d checks failed" % len(failures) if failures else "all checks hold")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
