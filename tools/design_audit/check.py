#!/usr/bin/env python3
"""Independent check of a designer filter.json against eqs. 19-22 on the FRF grid (plain Python).

usage: check.py plant.csv controller.csv disturbance.csv filter.json design.yaml axis
Prints JSON: worst margin of each equation (<= 0 holds) and its frequency, lists of violations.
eq19: alpha |d_k| - |1+L_k|  (relative: alpha|d|/|1+L| - 1)
eq20: r_m - |L_k + sigma|    (relative: 1 - |L+sigma|/r_m)
eq21: lambda_k |L_k| / |1+L_k| - 1 in band [b0 f_c, b1 f_c)
eq22: max(beta eta - rho, -eta, rho - 1)
"""
import cmath
import csv
import json
import math
import sys

AXES = ["x", "y", "tz", "z", "tx", "ty"]


def rows(path):
    with open(path) as fh:
        lines = [ln for ln in fh if ln.strip() and not ln.startswith("#")]
    r = csv.DictReader(lines)
    return list(r)


def cfg_read(path):
    c = {}
    for ln in open(path):
        ln = ln.split("#")[0].strip()
        if ":" in ln:
            k, v = ln.split(":", 1)
            c[k.strip()] = json.loads(v.strip())
    return c


def spectral_radius(M):
    # power iteration on M + I (primitive for nonnegative M), Collatz-Wielandt upper bound
    n = len(M)
    x = [1.0] * n
    hi = 0.0
    for _ in range(3000):
        y = [x[i] + sum(M[i][j] * x[j] for j in range(n)) for i in range(n)]
        r = [y[i] / x[i] for i in range(n) if x[i] > 0]
        lo, hi = min(r), max(r)
        s = max(y)
        x = [v / s for v in y]
        if hi - lo < 1e-14 * hi:
            break
    return hi - 1.0


def main():
    pp, cp, dp, fp, yp, axis = sys.argv[1:7]
    a = AXES.index(axis)
    P = rows(pp)
    C = rows(cp)
    D = rows(dp)
    flt = json.load(open(fp))
    cfg = cfg_read(yp)
    gm = 10 ** (cfg.get("gm_db", 4.0) / 20)
    ph = math.radians(cfg.get("pm_deg", 20.0))
    den = 2 * gm * (gm * math.cos(ph) - 1)
    sigma = (gm * gm - 1) / den
    rm = ((gm - 1) ** 2 + 2 * gm * (1 - math.cos(ph))) / den
    beta = cfg.get("beta", 2.0)
    band = cfg.get("gershgorin_band", [0.5, 2.0])
    f = [float(r["freq_hz"]) for r in P]
    n = len(f)
    ax = AXES[a]
    Pll = [complex(float(r["P_%s_%s_re" % (ax, ax)]), float(r["P_%s_%s_im" % (ax, ax)])) for r in P]
    Cl = [complex(float(r["C_%s_re" % ax]), float(r["C_%s_im" % ax])) for r in C]
    d = [float(r[ax]) for r in D]
    L0 = [p * c for p, c in zip(Pll, Cl)]
    fc = None
    for k in range(n - 1):
        m0, m1 = abs(L0[k]), abs(L0[k + 1])
        if m0 >= 1 > m1:
            t = math.log(m0) / (math.log(m0) - math.log(m1))
            fc = math.exp(math.log(f[k]) + t * (math.log(f[k + 1]) - math.log(f[k])))
            break
    out = {"f_c": fc}
    if not flt.get("feasible") or flt.get("rho") is None:
        out["note"] = "designer infeasible; nothing to check"
        print(json.dumps(out))
        return
    rho, eta, w0, alpha = flt["rho"], flt["eta"], flt["omega_rad_s"], flt["alpha"]
    L = []
    for k in range(n):
        s = 2j * math.pi * f[k]
        F = (s * s + 2 * rho * w0 * s + w0 * w0) / (s * s + 2 * eta * w0 * s + w0 * w0)
        L.append(L0[k] * F)
    e19 = [(alpha * d[k] / abs(1 + L[k]) - 1.0, f[k]) for k in range(n)]
    e20 = [(1.0 - abs(L[k] + sigma) / rm, f[k]) for k in range(n)]
    e21 = []
    if fc is not None:
        for k in range(n):
            if band[0] * fc <= f[k] < band[1] * fc:
                M = [[0.0] * 6 for _ in range(6)]
                for l in range(6):
                    for m in range(6):
                        if l != m:
                            plm = complex(float(P[k]["P_%s_%s_re" % (AXES[l], AXES[m])]), float(P[k]["P_%s_%s_im" % (AXES[l], AXES[m])]))
                            pmm = complex(float(P[k]["P_%s_%s_re" % (AXES[m], AXES[m])]), float(P[k]["P_%s_%s_im" % (AXES[m], AXES[m])]))
                            M[l][m] = abs(plm / pmm)
                lam = spectral_radius(M)
                e21.append((lam * abs(L[k]) / abs(1 + L[k]) - 1.0, f[k]))
    for nm, e in (("eq19", e19), ("eq20", e20), ("eq21", e21)):
        if e:
            w = max(e)
            out[nm + "_worst"] = w[0]
            out[nm + "_worst_f"] = w[1]
            out[nm + "_viol"] = [(round(v, 9), round(fk, 4)) for v, fk in e if v > 1e-9][:10]
            out[nm + "_nviol"] = sum(1 for v, fk in e if v > 1e-9)
    out["eq22"] = max(beta * eta - rho, -eta, rho - 1.0)
    out["alpha_bound"] = min(abs(1 + L[k]) / d[k] for k in range(n) if d[k] > 0)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
