#!/usr/bin/env python3
"""Independent brute-force check of the peak-filter design problem (Mae et al., eqs. 12-22).

Plain Python 3, standard library only.  Implements from the paper:
  F(s) = (s^2 + 2 rho w0 s + w0^2) / (s^2 + 2 eta w0 s + w0^2)            eq. 1
  L_k = P_ll C_l F  at every FRF point k (other axes' filters = 1)
  |W_S| = alpha |d_l|                                                       eq. 12
  eq. 19: alpha |d_k| <= |1 + L_k|
  eq. 14-15: circle centre -sigma, radius r_m;  eq. 20: |L_k + sigma| >= r_m
  eq. 16: lambda_k = Perron root of M, M_lm = |P_lm / P_mm| (l != m)
  eq. 17/21: lambda_k |L_k| <= |1 + L_k| for band_lo f_c <= f_k < band_hi f_c, f_c first gain
             crossover of |P_ll C_l| (interpolated log-log), lambda = 0 elsewhere
  eq. 22: 0 <= beta eta <= rho <= 1
alpha*(rho, eta) = min_k |1 + L_k| / |d_k|   (eq. 19 is linear in alpha for a fixed filter)
alpha*           = max over (rho, eta) meeting eqs. 20-22 of alpha*(rho, eta).

Disturbance (when not given): per region, mean removed, symmetric Hann window, DTFT exactly at the
FRF points, scaled 2/sum(w); d_r = (I + P C) e_r (eq. 10); |d_l| averaged over regions.
"""
import argparse
import cmath
import itertools
import json
import math
import operator
import sys
import time

AXES = ["x", "y", "tz", "z", "tx", "ty"]


# ----------------------------------------------------------------------------- IO
def read_csv(path):
    with open(path) as fh:
        lines = [ln.rstrip("\n") for ln in fh]
    i = 0
    while i < len(lines) and (lines[i].startswith("#") or not lines[i].strip()):
        i += 1
    header = [h.strip() for h in lines[i].split(",")]
    cols = {h: [] for h in header}
    for ln in lines[i + 1:]:
        if not ln.strip():
            continue
        parts = ln.split(",")
        for h, v in zip(header, parts):
            cols[h].append(v)
    return cols


def read_plant(path):
    c = read_csv(path)
    f = [float(v) for v in c["freq_hz"]]
    n = len(f)
    P = [[[0j] * 6 for _ in range(6)] for _ in range(n)]
    for o, ao in enumerate(AXES):
        for i, ai in enumerate(AXES):
            re = c["P_%s_%s_re" % (ao, ai)]
            im = c["P_%s_%s_im" % (ao, ai)]
            for k in range(n):
                P[k][o][i] = complex(float(re[k]), float(im[k]))
    return f, P


def read_controller(path):
    c = read_csv(path)
    f = [float(v) for v in c["freq_hz"]]
    C = [[0j] * 6 for _ in f]
    for a, ax in enumerate(AXES):
        re, im = c["C_%s_re" % ax], c["C_%s_im" % ax]
        for k in range(len(f)):
            C[k][a] = complex(float(re[k]), float(im[k]))
    return f, C


def read_errors(path):
    c = read_csv(path)
    t = [float(v) for v in c["t_s"]]
    reg = [int(v) for v in c["region"]]
    data = {ax: [float(v) for v in c[ax]] for ax in AXES}
    regions = []  # (T, [6 lists])
    start = 0
    for i in range(1, len(t) + 1):
        if i == len(t) or reg[i] != reg[start]:
            T = (t[i - 1] - t[start]) / (i - 1 - start)
            regions.append((reg[start], T, [data[ax][start:i] for ax in AXES]))
            start = i
    return regions


def read_disturbance(path):
    c = read_csv(path)
    f = [float(v) for v in c["freq_hz"]]
    return f, [[float(c[ax][k]) for ax in AXES] for k in range(len(f))]


def write_disturbance(path, f, d):
    with open(path, "w") as fh:
        fh.write("# |d| estimated by /tmp/audit/brute.py (eq. 10, Hann DTFT at FRF points, region mean)\n")
        fh.write("freq_hz," + ",".join(AXES) + "\n")
        for k in range(len(f)):
            fh.write(repr(f[k]) + "," + ",".join(repr(v) for v in d[k]) + "\n")


def read_config(path):
    cfg = {}
    if not path:
        return cfg
    txt = open(path).read()
    try:
        return json.loads(txt)
    except ValueError:
        pass
    for ln in txt.splitlines():
        ln = ln.split("#")[0].strip()
        if not ln or ":" not in ln:
            continue
        k, v = ln.split(":", 1)
        v = v.strip()
        if v.startswith("["):
            cfg[k.strip()] = [float(x) for x in v.strip("[]").split(",")]
        else:
            cfg[k.strip()] = float(v)
    return cfg


# ----------------------------------------------------------------------------- spectra
def hann(n):
    return [0.5 * (1.0 - math.cos(2.0 * math.pi * i / (n - 1))) for i in range(n)]


def region_spectra(regions, freqs):
    """Per region: list over freqs of 6 complex amplitudes (exact DTFT, Hann, 2/sum(w))."""
    out = []
    for (_, T, sig) in regions:
        n = len(sig[0])
        w = hann(n)
        sw = sum(w)
        xw = []
        for s in sig:
            m = sum(s) / n
            xw.append([wi * (si - m) for wi, si in zip(w, s)])
        spec = []
        for f in freqs:
            z = cmath.exp(-2j * math.pi * f * T)
            # phasors z^n, n = 0..N-1 (recomputed exactly every 2048 samples to limit drift)
            ph = []
            for b in range(0, n, 2048):
                z0 = cmath.exp(-2j * math.pi * f * T * b)
                cnt = min(2048, n - b)
                ph.extend(itertools.accumulate(itertools.repeat(z, cnt - 1), operator.mul, initial=z0))
            spec.append([sum(map(operator.mul, x, ph)) * (2.0 / sw) for x in xw])
        out.append(spec)
    return out


def disturbance_from_errors(P, C, spectra):
    n = len(P)
    R = len(spectra)
    d = [[0.0] * 6 for _ in range(n)]
    eavg = [[0.0] * 6 for _ in range(n)]
    for spec in spectra:
        for k in range(n):
            e = spec[k]
            for l in range(6):
                dl = e[l] + sum(P[k][l][m] * C[k][m] * e[m] for m in range(6))
                d[k][l] += abs(dl) / R
                eavg[k][l] += abs(e[l]) / R
    return d, eavg


def find_peak(freqs, amp, axis):
    vals = [a[axis] for a in amp]
    i = max(range(len(vals)), key=lambda k: vals[k])
    f = freqs[i]
    if 0 < i < len(vals) - 1 and vals[i] > vals[i - 1] and vals[i] > vals[i + 1]:
        x0, x1, x2 = (math.log(freqs[j]) for j in (i - 1, i, i + 1))
        y0, y1, y2 = (math.log(vals[j]) for j in (i - 1, i, i + 1))
        den = (x0 - x1) * (x0 - x2) * (x1 - x2)
        a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
        b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / den
        f = math.exp(-b / (2 * a))
    return f, i


# ----------------------------------------------------------------------------- eq. 16
def perron_root(M):
    """Spectral radius of a nonnegative 6x6 matrix: power iteration on M + I with
    Collatz-Wielandt bounds (exact for nonnegative matrices)."""
    n = len(M)
    x = [1.0] * n
    lo = hi = 0.0
    for it in range(5000):
        y = [x[i] + sum(M[i][j] * x[j] for j in range(n)) for i in range(n)]
        ratios = [y[i] / x[i] for i in range(n) if x[i] > 1e-280]
        lo, hi = min(ratios), max(ratios)
        s = max(y)
        x = [v / s for v in y]
        if hi - lo <= 1e-13 * hi:
            break
    return hi - 1.0, hi - lo


def char_poly_roots_check(M):
    """Independent eigenvalue check (Faddeev-LeVerrier + Durand-Kerner)."""
    n = len(M)
    I = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    Mk = [row[:] for row in I]
    coeffs = [1.0]
    Mprev = [[0.0] * n for _ in range(n)]
    c = 1.0
    AM = None
    for k in range(1, n + 1):
        # M_k = A M_{k-1} + c_{n-k+1} I
        if k == 1:
            Mk = [row[:] for row in I]
        else:
            Mk = [[sum(M[i][l] * Mprev[l][j] for l in range(n)) + (coeffs[-1] if i == j else 0.0)
                   for j in range(n)] for i in range(n)]
        AM = [[sum(M[i][l] * Mk[l][j] for l in range(n)) for j in range(n)] for i in range(n)]
        c = -sum(AM[i][i] for i in range(n)) / k
        coeffs.append(c)
        Mprev = Mk
    # polynomial x^n + c1 x^{n-1} + ... + cn
    def p(x):
        v = 0j
        for a in coeffs:
            v = v * x + a
        return v
    roots = [(0.4 + 0.9j) ** i for i in range(n)]
    for _ in range(2000):
        new = []
        for i, r in enumerate(roots):
            den = 1 + 0j
            for j, s in enumerate(roots):
                if i != j:
                    den *= (r - s)
            new.append(r - p(r) / den if den != 0 else r)
        roots = new
    return max(abs(r) for r in roots)


# ----------------------------------------------------------------------------- problem
class Problem:
    def __init__(self, f, P, C, d, axis, omega, cfg):
        self.f = f
        self.n = len(f)
        self.axis = axis
        self.w0 = omega
        gm = 10 ** (cfg.get("gm_db", 4.0) / 20.0)
        phi = math.radians(cfg.get("pm_deg", 20.0))
        den = 2 * gm * (gm * math.cos(phi) - 1)
        self.sigma = (gm * gm - 1) / den
        self.rm = ((gm - 1) ** 2 + 2 * gm * (1 - math.cos(phi))) / den
        self.beta = cfg.get("beta", 2.0)
        band = cfg.get("gershgorin_band", [0.5, 2.0])
        self.w = [2 * math.pi * fk for fk in f]
        self.L0 = [P[k][axis][axis] * C[k][axis] for k in range(self.n)]
        self.d = [d[k][axis] for k in range(self.n)]
        mag = [abs(v) for v in self.L0]
        self.fc = None
        for k in range(self.n - 1):
            if mag[k] >= 1.0 and mag[k + 1] < 1.0:
                y0, y1 = math.log(mag[k]), math.log(mag[k + 1])
                t = y0 / (y0 - y1) if y0 != y1 else 0.0
                self.fc = math.exp(math.log(f[k]) + t * (math.log(f[k + 1]) - math.log(f[k])))
                break
        self.lam_raw = []
        self.perron_gap = 0.0
        for k in range(self.n):
            M = [[0.0 if l == m else abs(P[k][l][m] / P[k][m][m]) for m in range(6)] for l in range(6)]
            lam, gap = perron_root(M)
            self.perron_gap = max(self.perron_gap, gap)
            self.lam_raw.append(lam)
        self.band = None
        self.lam = [0.0] * self.n
        if self.fc is not None:
            self.band = (band[0] * self.fc, band[1] * self.fc)
            for k in range(self.n):
                if self.band[0] <= f[k] < self.band[1]:
                    self.lam[k] = self.lam_raw[k]
        self.gidx = [k for k in range(self.n) if self.lam[k] > 0]
        self.didx = [k for k in range(self.n) if self.d[k] > 0]
        self.nevals = 0
        self._cache_eta = None

    def _prep(self, eta):
        if self._cache_eta == eta:
            return
        w0 = self.w0
        A, B = [], []
        for k in range(self.n):
            s = 1j * self.w[k]
            Fd = s * s + 2 * eta * w0 * s + w0 * w0
            A.append(self.L0[k] * (s * s + w0 * w0) / Fd)
            B.append(self.L0[k] * (2 * w0 * s) / Fd)
        self.A, self.B = A, B
        self._cache_eta = eta

    def loop(self, rho, eta):
        self._prep(eta)
        return [a + rho * b for a, b in zip(self.A, self.B)]

    def evaluate(self, rho, eta, detail=False):
        """Returns dict: g20, g21, g22 (<= 0 holds), alpha bound (eq. 19), argmins."""
        self.nevals += 1
        L = self.loop(rho, eta)
        sig, rm = self.sigma, self.rm
        c20 = [1.0 - abs(v + sig) / rm for v in L]
        k20 = max(range(self.n), key=c20.__getitem__)
        g21, k21 = -1.0, None
        for k in self.gidx:
            v = self.lam[k] * abs(L[k]) / abs(1 + L[k]) - 1.0
            if v > g21 or k21 is None:
                g21, k21 = v, k
        if k21 is None:
            g21 = -1.0
        ab, k19 = math.inf, None
        for k in self.didx:
            v = abs(1 + L[k]) / self.d[k]
            if v < ab:
                ab, k19 = v, k
        g22 = max(self.beta * eta - rho, -eta, rho - 1.0)
        r = dict(rho=rho, eta=eta, g20=c20[k20], f20=self.f[k20], g21=g21,
                 f21=self.f[k21] if k21 is not None else None, g22=g22,
                 alpha_bound=ab, f19=self.f[k19] if k19 is not None else None)
        if detail:
            r["c20"], r["L"] = c20, L
        return r

    @staticmethod
    def feasible(r, tol=1e-9):
        return r["g20"] <= tol and r["g21"] <= tol and r["g22"] <= tol

    def alpha_plain(self):
        return min(abs(1 + self.L0[k]) / self.d[k] for k in self.didx)

    def plain_checks(self):
        c20 = max(1.0 - abs(v + self.sigma) / self.rm for v in self.L0)
        g21 = max([self.lam[k] * abs(self.L0[k]) / abs(1 + self.L0[k]) - 1.0 for k in self.gidx] or [-1.0])
        return c20, g21


def logspace(a, b, n):
    la, lb = math.log(a), math.log(b)
    return [math.exp(la + (lb - la) * i / (n - 1)) for i in range(n)]


def search(pb, verbose=True):
    t0 = time.time()
    best = None
    evaluated = []

    def consider(rho, eta):
        nonlocal best
        if not (eta > 0 and rho > 0):
            return None
        # project onto eq. 22 boundary (the optimum is often on it)
        rho = min(rho, 1.0)
        if pb.beta * eta > rho:
            return None
        r = pb.evaluate(rho, eta)
        if pb.feasible(r):
            evaluated.append(r)
            if best is None or r["alpha_bound"] > best["alpha_bound"]:
                best = r
        return r

    etas = logspace(1e-5, 1.0 / pb.beta, 70)
    rhos = logspace(1e-4, 1.0, 70)
    for eta in etas:  # coarse 2-D grid (eta outer: the loop is affine in rho for fixed eta)
        for rho in rhos:
            consider(rho, eta)
        consider(1.0, eta)                  # boundary rho = 1
        consider(pb.beta * eta, eta)        # boundary rho = beta eta
    if verbose:
        print("coarse: %d evals, %d feasible, best %s (%.1fs)" % (pb.nevals, len(evaluated),
              None if best is None else "%.6g at rho %.5g eta %.5g" % (best["alpha_bound"], best["rho"], best["eta"]),
              time.time() - t0), file=sys.stderr)
    if best is None:
        return None, evaluated
    # seeds: the best few coarse points that are not adjacent to each other
    seeds = []
    for r in sorted(evaluated, key=lambda r: -r["alpha_bound"]):
        if all(abs(math.log(r["rho"] / s["rho"])) > 0.4 or abs(math.log(r["eta"] / s["eta"])) > 0.4 for s in seeds):
            seeds.append(r)
        if len(seeds) >= 6:
            break
    step_r = math.log(rhos[1] / rhos[0])
    step_e = math.log(etas[1] / etas[0])
    for sd in seeds:
        cr, ce = sd["rho"], sd["eta"]
        sr, se = 2 * step_r, 2 * step_e
        loc = sd
        for it in range(7):
            m = 8
            for i in range(-m, m + 1):
                eta = ce * math.exp(se * i / m)
                for j in range(-m, m + 1):
                    consider(cr * math.exp(sr * j / m), eta)
                consider(1.0, eta)
                consider(pb.beta * eta, eta)
            # best in this neighbourhood
            cand = [r for r in evaluated if abs(math.log(r["rho"] / cr)) <= sr * 1.001 and
                    abs(math.log(r["eta"] / ce)) <= se * 1.001]
            if cand:
                loc = max(cand, key=lambda r: r["alpha_bound"])
                cr, ce = loc["rho"], loc["eta"]
            sr /= 3.0
            se /= 3.0
    if verbose:
        print("refined: %d evals, best %.7g at rho %.6g eta %.6g (%.1fs)" % (
            pb.nevals, best["alpha_bound"], best["rho"], best["eta"], time.time() - t0), file=sys.stderr)
    return best, evaluated


def _quad_infeasible(a, b, c):
    """Open set where a r^2 + b r + c < 0, as list of (lo, hi)."""
    inf = math.inf
    if abs(a) < 1e-300:
        if abs(b) < 1e-300:
            return [(-inf, inf)] if c < 0 else []
        r = -c / b
        return [(-inf, r)] if b > 0 else [(r, inf)]
    D = b * b - 4 * a * c
    if D <= 0:
        return [] if a > 0 else [(-inf, inf)]
    sq = math.sqrt(D)
    q = -0.5 * (b + math.copysign(sq, b))
    r1, r2 = sorted((q / a, c / q if q != 0 else q / a))
    return [(r1, r2)] if a > 0 else [(-inf, r1), (r2, inf)]


def _subtract(intervals, holes):
    out = intervals
    for (hl, hh) in holes:
        nxt = []
        for (lo, hi) in out:
            if hh <= lo or hl >= hi:
                nxt.append((lo, hi))
                continue
            if hl > lo:
                nxt.append((lo, hl))
            if hh < hi:
                nxt.append((hh, hi))
        out = nxt
        if not out:
            break
    return out


def feasible_rho_set(pb, eta):
    """Exact set of rho in [beta eta, 1] meeting eqs. 20 and 21 (the loop is affine in rho)."""
    pb._prep(eta)
    S = [(pb.beta * eta, 1.0)]
    sig, r2 = pb.sigma, pb.rm * pb.rm
    for k in range(pb.n):
        u, v = pb.A[k] + sig, pb.B[k]
        a = v.real * v.real + v.imag * v.imag
        b = 2 * (u.real * v.real + u.imag * v.imag)
        c = u.real * u.real + u.imag * u.imag - r2
        S = _subtract(S, _quad_infeasible(a, b, c))
        if not S:
            return S
    for k in pb.gidx:
        l2 = pb.lam[k] ** 2
        A, B = pb.A[k], pb.B[k]
        u = 1 + A
        a = (1 - l2) * (B.real ** 2 + B.imag ** 2)
        b = 2 * (u.real * B.real + u.imag * B.imag) - l2 * 2 * (A.real * B.real + A.imag * B.imag)
        c = (u.real ** 2 + u.imag ** 2) - l2 * (A.real ** 2 + A.imag ** 2)
        S = _subtract(S, _quad_infeasible(a, b, c))
        if not S:
            return S
    return S


def alpha_bound_rho(pb, rho):
    A, B, d = pb.A, pb.B, pb.d
    return min(abs(1 + A[k] + rho * B[k]) / d[k] for k in pb.didx)


def best_rho_for_eta(pb, eta, nsamp=60):
    S = feasible_rho_set(pb, eta)
    best = (-1.0, None)
    for (lo, hi) in S:
        m = nsamp if hi - lo > 1e-9 else 1
        xs = [lo + (hi - lo) * i / max(m - 1, 1) for i in range(m)]
        vals = [alpha_bound_rho(pb, x) for x in xs]
        i = max(range(len(xs)), key=vals.__getitem__)
        a_, b_ = xs[max(i - 1, 0)], xs[min(i + 1, len(xs) - 1)]
        fb, xb = vals[i], xs[i]
        gr = (math.sqrt(5) - 1) / 2
        for _ in range(40):
            if b_ - a_ < 1e-12:
                break
            x1 = b_ - gr * (b_ - a_)
            x2 = a_ + gr * (b_ - a_)
            f1, f2 = alpha_bound_rho(pb, x1), alpha_bound_rho(pb, x2)
            if f1 > fb:
                fb, xb = f1, x1
            if f2 > fb:
                fb, xb = f2, x2
            if f1 >= f2:
                b_ = x2
            else:
                a_ = x1
        if fb > best[0]:
            best = (fb, xb)
    return best


def search_exact(pb, verbose=True):
    """Outer search over eta (log grid, then refinement); inner exact feasible rho set."""
    t0 = time.time()
    lo_e, hi_e = 1e-6, 1.0 / pb.beta
    etas = logspace(lo_e, hi_e, 121)
    table = []
    for e in etas:
        a, r = best_rho_for_eta(pb, e)
        table.append((e, a, r))
    ok = [t for t in table if t[2] is not None]
    if verbose:
        print("exact-rho coarse: %d etas feasible of %d (%.1fs)" % (len(ok), len(etas), time.time() - t0),
              file=sys.stderr)
    if not ok:
        return None, table
    # refine around the local maxima of the coarse table (top 4)
    idx = [i for i in range(len(table)) if table[i][2] is not None and
           (i == 0 or table[i][1] >= table[i - 1][1]) and (i == len(table) - 1 or table[i][1] >= table[i + 1][1])]
    idx = sorted(idx, key=lambda i: -table[i][1])[:4]
    allpts = list(ok)
    step = math.log(etas[1] / etas[0])
    for i in idx:
        ce, span = table[i][0], step
        for it in range(6):
            pts = [ce * math.exp(span * j / 6) for j in range(-6, 7)]
            loc = []
            for e in pts:
                if not (0 < e <= hi_e):
                    continue
                a, r = best_rho_for_eta(pb, e)
                if r is not None:
                    loc.append((e, a, r))
            allpts.extend(loc)
            if loc:
                ce = max(loc, key=lambda t: t[1])[0]
            span /= 4.0
    e, a, r = max(allpts, key=lambda t: t[1])
    if verbose:
        print("exact-rho refined: alpha %.7g rho %.6g eta %.6g (%.1fs)" % (a, r, e, time.time() - t0),
              file=sys.stderr)
    return (e, a, r), table


def describe_active(pb, r, alpha, tol=1e-3):
    act = []
    g19 = alpha / r["alpha_bound"] - 1.0 if r["alpha_bound"] > 0 else math.inf
    if g19 >= -tol:
        act.append("ws_19@%.3gHz" % r["f19"])
    if r["g20"] >= -tol:
        act.append("circle_20@%.3gHz" % r["f20"])
    if r["g21"] >= -tol and r["f21"] is not None:
        act.append("gershgorin_21@%.3gHz" % r["f21"])
    if abs(r["rho"] - 1.0) <= tol:
        act.append("rho=1")
    if abs(pb.beta * r["eta"] - r["rho"]) <= tol * r["rho"]:
        act.append("rho=beta*eta")
    return act


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plant", required=True)
    ap.add_argument("--controller", required=True)
    ap.add_argument("--errors")
    ap.add_argument("--disturbance")
    ap.add_argument("--write-disturbance")
    ap.add_argument("--axis", default="x")
    ap.add_argument("--omega", type=float, help="rad/s (default: own peak estimate)")
    ap.add_argument("--config")
    ap.add_argument("--filter", help="designer filter.json to check (its omega is used unless --omega)")
    ap.add_argument("--out")
    ap.add_argument("--no-search", action="store_true")
    a = ap.parse_args()
    t0 = time.time()
    cfg = read_config(a.config)
    axis = AXES.index(a.axis)
    f, P = read_plant(a.plant)
    fc, C = read_controller(a.controller)
    assert len(fc) == len(f) and all(abs(x - y) <= 1e-9 * x for x, y in zip(f, fc)), "grids differ"
    res = {"axis": a.axis}
    own_omega = None
    if a.errors:
        regions = read_errors(a.errors)
        spectra = region_spectra(regions, f)
        dest, eavg = disturbance_from_errors(P, C, spectra)
        fpk, ipk = find_peak(f, eavg, axis)
        own_omega = 2 * math.pi * fpk
        res["own_omega_rad_s"] = own_omega
        res["own_f_peak_hz"] = fpk
        res["regions"] = [(r[0], len(r[2][0]), r[1]) for r in regions]
        if a.write_disturbance:
            write_disturbance(a.write_disturbance, f, dest)
        print("spectra done (%.1fs), own peak %.5f Hz" % (time.time() - t0, fpk), file=sys.stderr)
    if a.disturbance:
        fd, d = read_disturbance(a.disturbance)
        assert len(fd) == len(f)
        if a.errors:
            rel = max(abs(x[axis] - y[axis]) / max(y[axis], 1e-300) for x, y in zip(dest, d))
            res["own_vs_given_disturbance_max_rel_diff"] = rel
        res["disturbance"] = "given"
    else:
        d = dest
        res["disturbance"] = "own estimate"
    filt = json.load(open(a.filter)) if a.filter else None
    omega = a.omega or (filt and filt.get("omega_rad_s")) or own_omega
    res["omega_rad_s"] = omega
    pb = Problem(f, P, C, d, axis, omega, cfg)
    res.update(sigma=pb.sigma, r_m=pb.rm, beta=pb.beta, f_c_hz=pb.fc, band_hz=pb.band,
               perron_max_gap=pb.perron_gap, lambda_max_in_band=max(pb.lam) if pb.gidx else 0.0)
    # independent Perron check at the point of the largest lambda in the band
    if pb.gidx:
        k = max(pb.gidx, key=lambda k: pb.lam[k])
        M = [[0.0 if l == m else abs(P[k][l][m] / P[k][m][m]) for m in range(6)] for l in range(6)]
        res["perron_check"] = [pb.lam[k], char_poly_roots_check(M)]
    res["alpha_plain"] = pb.alpha_plain()
    res["plain_g20_g21"] = pb.plain_checks()
    if filt is not None and filt.get("rho") is not None:
        r = pb.evaluate(filt["rho"], filt["eta"])
        alpha = filt.get("alpha") or 0.0
        r["g19"] = alpha / r["alpha_bound"] - 1.0
        r["alpha_designer"] = alpha
        r["active"] = describe_active(pb, r, alpha)
        res["designer_check"] = r
    if not a.no_search:
        t1 = time.time()
        ex, table = search_exact(pb)
        res["exact_search_s"] = time.time() - t1
        if ex is not None:
            e, al, rh = ex
            rr = pb.evaluate(rh, e)
            rr["active"] = describe_active(pb, rr, rr["alpha_bound"])
            res["exact"] = rr
        res["eta_profile"] = [(t[0], t[1], t[2]) for t in table[::6]]
        t1 = time.time()
        best, ev = search(pb)
        res["grid_search_s"] = time.time() - t1
        if ex is not None and (best is None or rr["alpha_bound"] >= best["alpha_bound"]) and pb.feasible(rr):
            best = rr
        if best is not None:
            best = dict(best)
            best["active"] = describe_active(pb, best, best["alpha_bound"])
            res["alpha_star"] = best["alpha_bound"]
            res["best"] = best
            if "designer_check" in res and res["designer_check"]["alpha_designer"]:
                res["ratio"] = res["designer_check"]["alpha_designer"] / best["alpha_bound"]
        else:
            res["alpha_star"] = None
        res["nevals"] = pb.nevals
    res["runtime_s"] = time.time() - t0
    txt = json.dumps(res, indent=1)
    if a.out:
        open(a.out, "w").write(txt)
    print(txt)


if __name__ == "__main__":
    main()
