#!/usr/bin/env python3
"""Design audit, one case at a time (one heavy process at a time, nice 10):

usage: run.py [--cases DIR] [--build DIR] [case ...]   (defaults build/design_audit/cases, build)

Per case: `stage_sim export` of its scenario; `designer design` with its own disturbance estimate;
the disturbance written once by brute_force.py (eq. 10, independent code) and the designer again with
it; brute_force.py's global optimum of eqs. 19-22 at the designer's omega with the same disturbance and
settings (and its check of the designer's filter); check.py's independent check of both filters.
Everything lands in the case's directory (log.txt has every command); ~40-100 s per case.
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
BF = os.path.join(REPO, "tests", "data", "strong_cross_coupling", "brute_force.py")
CHK = os.path.join(HERE, "check.py")
ROOT = SIM = DES = None


def sh(cmd, log, timeout=900):
    t0 = time.time()
    try:
        p = subprocess.run(["nice", "-n", "10"] + cmd, capture_output=True, text=True, timeout=timeout)
        rc, out, err = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired as e:
        rc, out, err = "TIMEOUT", e.stdout or "", e.stderr or ""
    dt = time.time() - t0
    with open(log, "a") as fh:
        fh.write("$ %s\n# rc=%s %.2fs\n--stdout--\n%s\n--stderr--\n%s\n" % (" ".join(cmd), rc, dt, str(out)[-4000:], str(err)[-4000:]))
    return rc, out, err, dt


def jl(path):
    try:
        return json.load(open(path))
    except Exception:
        return None


def run_case(name):
    d = os.path.join(ROOT, name)
    meta = json.load(open(os.path.join(d, "meta.json")))
    ax = meta["axis"]
    ex = os.path.join(d, "exp")
    log = os.path.join(d, "log.txt")
    open(log, "w").close()
    res = {"name": name, "axis": ax, "design": meta["design"], "note": meta["note"]}
    cfg = os.path.join(d, "design.yaml")
    rc, _, err, dt = sh([SIM, "export", "--scenario", os.path.join(d, "scenario.yaml"), "--out", ex, "--quiet"], log)
    res["export_rc"], res["export_s"] = rc, dt
    if rc != 0:
        res["export_err"] = err[-500:]
        return res
    P, C, E = (os.path.join(ex, x) for x in ("plant.csv", "controller.csv", "errors.csv"))
    dist = os.path.join(d, "dist.csv")
    common = ["--plant", P, "--controller", C, "--errors", E, "--axis", ax, "--config", cfg]
    # designer, own disturbance estimate
    f_own = os.path.join(d, "f_own.json")
    rc, out, err, dt = sh([DES, "design"] + common + ["--out", f_own], log, timeout=600)
    res["own"] = {"rc": rc, "s": dt, "stdout": out.strip()[-300:], "stderr": err.strip()[-300:]}
    # disturbance written once by the brute force (no search)
    rc, out, err, dt = sh(["python3", BF, "--plant", P, "--controller", C, "--errors", E, "--write-disturbance", dist,
                           "--axis", ax, "--config", cfg, "--no-search", "--out", os.path.join(d, "bf_dist.json")], log)
    res["bf_dist_rc"] = rc
    bfd = jl(os.path.join(d, "bf_dist.json")) or {}
    res["bf_own_omega"] = bfd.get("own_omega_rad_s")
    # designer with the same disturbance
    f_d = os.path.join(d, "f_dist.json")
    rc, out, err, dt = sh([DES, "design"] + common + ["--disturbance", dist, "--out", f_d], log, timeout=600)
    res["dist"] = {"rc": rc, "s": dt, "stdout": out.strip()[-300:], "stderr": err.strip()[-300:]}
    fd = jl(f_d)
    omega = fd.get("omega_rad_s") if fd else None
    if not omega:
        fo = jl(f_own)
        omega = fo.get("omega_rad_s") if fo else bfd.get("own_omega_rad_s")
    res["omega"] = omega
    # brute force global optimum at the designer's omega, same disturbance and settings
    bfargs = ["python3", BF, "--plant", P, "--controller", C, "--disturbance", dist, "--axis", ax,
              "--omega", repr(omega), "--config", cfg]
    if fd and fd.get("feasible"):
        bfargs += ["--filter", f_d]
    rc, out, err, dt = sh(bfargs + ["--out", os.path.join(d, "bf.json")], log)
    res["bf_rc"], res["bf_s"] = rc, dt
    # own-estimate filter checked against the common disturbance
    fo = jl(f_own)
    if fo and fo.get("feasible"):
        sh(["python3", BF, "--plant", P, "--controller", C, "--disturbance", dist, "--axis", ax,
            "--omega", repr(fo["omega_rad_s"]), "--config", cfg, "--filter", f_own, "--no-search",
            "--out", os.path.join(d, "bf_owncheck.json")], log)
    # independent checks
    for tag, fj in (("chk_dist", f_d), ("chk_own", f_own)):
        if os.path.exists(fj):
            rc, out, err, dt = sh(["python3", CHK, P, C, dist, fj, cfg, ax], log)
            try:
                res[tag] = json.loads(out)
            except Exception:
                res[tag] = {"err": err[-300:]}
    return res


def main():
    global ROOT, SIM, DES
    ap = argparse.ArgumentParser(description="design audit against brute_force.py")
    ap.add_argument("--cases", default="build/design_audit/cases", help="cases made by gen.py")
    ap.add_argument("--build", default="build", help="CMake build directory with stage_sim and designer")
    ap.add_argument("names", nargs="*", help="cases to run (default: all)")
    a = ap.parse_args()
    ROOT = a.cases
    SIM = os.path.join(a.build, "stage_sim", "stage_sim")
    DES = os.path.join(a.build, "designer", "designer")
    for exe in (SIM, DES):
        if not os.access(exe, os.X_OK):
            sys.exit("run.py: %s is not an executable (build the project, or give --build)" % exe)
    if not os.path.isdir(ROOT):
        sys.exit("run.py: no cases in %s (run gen.py --out %s first)" % (ROOT, ROOT))
    names = a.names or sorted(os.listdir(ROOT))
    for nm in names:
        t0 = time.time()
        r = run_case(nm)
        r["case_s"] = time.time() - t0
        json.dump(r, open(os.path.join(ROOT, nm, "result.json"), "w"), indent=1)
        print("%s done %.0fs" % (nm, r["case_s"]), flush=True)


if __name__ == "__main__":
    main()
