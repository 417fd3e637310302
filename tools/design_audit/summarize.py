#!/usr/bin/env python3
"""The audit's table: per case alpha / alpha* (designer with the common disturbance, and with its own
estimate), feasibility agreement, binding constraints, violations found by check.py; flags LOW (< 0.97
alpha*), FEAS-DISAGREE, VIOL. Writes summary.json next to the cases.

usage: summarize.py [--cases DIR]   (default build/design_audit/cases)
"""
import argparse
import json
import os

ap = argparse.ArgumentParser(description="design audit table")
ap.add_argument("--cases", default="build/design_audit/cases")
ROOT = ap.parse_args().cases


def jl(p):
    try:
        return json.load(open(p))
    except Exception:
        return None


rows = []
for nm in sorted(os.listdir(ROOT)):
    d = os.path.join(ROOT, nm)
    if not os.path.isdir(d):
        continue
    r = jl(os.path.join(d, "result.json"))
    if not r:
        continue
    fd = jl(os.path.join(d, "f_dist.json")) or {}
    fo = jl(os.path.join(d, "f_own.json")) or {}
    bf = jl(os.path.join(d, "bf.json")) or {}
    ds = r["design"]
    a_star = bf.get("alpha_star")
    ad = fd.get("alpha") if fd.get("feasible") else None
    ao = fo.get("alpha") if fo.get("feasible") else None
    best = bf.get("best") or {}
    feas_d = bool(fd.get("feasible"))
    feas_bf = a_star is not None
    viol = []
    for tag in ("chk_dist", "chk_own"):
        c = r.get(tag) or {}
        for e in ("eq19", "eq20", "eq21"):
            if c.get(e + "_nviol"):
                viol.append("%s:%s n=%d worst %.3g@%.3gHz" % (tag[4:], e, c[e + "_nviol"], c[e + "_worst"], c[e + "_worst_f"]))
        if c.get("eq22", -1) > 1e-12:
            viol.append("%s:eq22 %.3g" % (tag[4:], c["eq22"]))
    bind_d = ",".join("%s@%.3g" % (a["constraint"].replace("params_22_", ""), a.get("f_hz", 0)) for a in fd.get("active_constraints", []))
    bc = bf.get("designer_check") or {}
    row = dict(
        name=nm, axis=r["axis"], gm=ds.get("gm_db", 4), pm=ds.get("pm_deg", 20), beta=ds.get("beta", 2),
        band=ds.get("gershgorin_band"), f_hz=(r.get("omega") or 0) / 6.283185307179586,
        own_omega=fo.get("omega_rad_s"), dist_omega=fd.get("omega_rad_s"), bf_own_omega=r.get("bf_own_omega"),
        rc_own=r.get("own", {}).get("rc"), rc_dist=r.get("dist", {}).get("rc"),
        t_own=r.get("own", {}).get("s"), t_dist=r.get("dist", {}).get("s"),
        alpha_d=ad, alpha_own=ao, alpha_star=a_star,
        ratio=(ad / a_star) if ad and a_star else None,
        ratio_own=(ao / a_star) if ao and a_star else None,
        rho_d=fd.get("rho"), eta_d=fd.get("eta"), rho_s=best.get("rho"), eta_s=best.get("eta"),
        feas_d=feas_d, feas_own=bool(fo.get("feasible")), feas_bf=feas_bf,
        bind_d=bind_d, bind_bf=",".join(best.get("active", [])), bind_chk=",".join(bc.get("active", [])),
        warn=fd.get("warnings", []) + ["OWN:" + w for w in fo.get("warnings", []) if w not in fd.get("warnings", [])],
        viol=viol, gs=(fd.get("global_seed") or {}).get("used"),
        band_d=(fd.get("gershgorin") or {}).get("band_hz"), band_bf=bf.get("band_hz"),
        lam_max=bf.get("lambda_max_in_band"), stderr=r.get("dist", {}).get("stderr", "")[:200],
        export_rc=r.get("export_rc"))
    rows.append(row)

json.dump(rows, open(os.path.join(ROOT, "summary.json"), "w"), indent=1)
f = lambda v, p="%.4g": "-" if v is None else p % v
for w in rows:
    flag = ""
    if w["feas_d"] != w["feas_bf"] or w["feas_own"] != w["feas_bf"]:
        flag += " FEAS-DISAGREE"
    if w["ratio"] is not None and w["ratio"] < 0.97:
        flag += " LOW"
    if w["ratio_own"] is not None and w["ratio_own"] < 0.97:
        flag += " LOW-own"
    if w["viol"]:
        flag += " VIOL"
    print("%-20s %-2s gm%.1f pm%.0f b%.2f f=%.3gHz rc=%s/%s a_d=%s a_own=%s a*=%s r=%s r_own=%s  d(%s,%s) bf(%s,%s) t=%s s" % (
        w["name"], w["axis"], w["gm"], w["pm"], w["beta"], w["f_hz"], w["rc_own"], w["rc_dist"], f(w["alpha_d"]),
        f(w["alpha_own"]), f(w["alpha_star"]), f(w["ratio"], "%.4f"), f(w["ratio_own"], "%.4f"), f(w["rho_d"]), f(w["eta_d"]),
        f(w["rho_s"]), f(w["eta_s"]), f(w["t_dist"], "%.2f")) + flag)
    print("    bind_d=[%s] bind_bf=[%s] bind@designer=[%s] gs_used=%s lam=%s band_d=%s band_bf=%s" % (
        w["bind_d"], w["bind_bf"], w["bind_chk"], w["gs"], f(w["lam_max"]),
        w["band_d"] and "[%.2f,%.2f]" % tuple(w["band_d"]), w["band_bf"] and "[%.2f,%.2f]" % tuple(w["band_bf"])))
    if w["warn"] or w["viol"] or w["stderr"]:
        print("    warn=%s viol=%s stderr=%s" % (w["warn"], w["viol"], w["stderr"]))
    if w["own_omega"] and w["dist_omega"] and abs(w["own_omega"] - w["dist_omega"]) > 1e-9:
        print("    OMEGA differs own %.6g dist %.6g" % (w["own_omega"], w["dist_omega"]))
