#!/usr/bin/python3
"""Checks a primal point against a CBF file in the file's own terms (independent of our reader): the
objective and the largest violation of every variable and constraint cone.

Usage: /usr/bin/python3 check_cbf_point.py FILE.cbf[.gz] POINT.json
  POINT.json: `designer solve-cbf --json` output (its "x", in the file's variable order).
Prints: objective (with OBJBCOORD, in the file's sense) and max violation, absolute and relative, where a
row's violation is relative to 1 + the largest |term| of that row (|a_ij x_j| and |b_i|), so that
cancellation in a large row is not mistaken for infeasibility. Cones: L= |v|, L+ max(0, -v), L- max(0, v),
F none, Q max(0, ||v_1..|| - v_0), QR (2 v_0 v_1 >= ||v_2..||^2, v_0, v_1 >= 0) through the linear map
onto Q ((v_0 + v_1) / sqrt 2, (v_0 - v_1) / sqrt 2, v_2..). One line, tab-separated:
  objective  max_abs_violation  max_rel_violation  where(the worst block)
"""
import gzip
import json
import math
import sys


def lines_of(path):
    op = gzip.open if path.endswith(".gz") else open
    with op(path, "rt") as f:
        for line in f:
            s = line.strip()
            if s and not s.startswith("#"):
                yield s


def parse(path):
    it = lines_of(path)
    d = {"sense": "MIN", "var": [], "con": [], "obja": {}, "objb": 0.0, "a": [], "b": {}}
    for s in it:
        if s == "OBJSENSE":
            d["sense"] = next(it)
        elif s in ("VAR", "CON"):
            n, k = (int(t) for t in next(it).split())
            d[s.lower() + "_n"] = n
            d[s.lower()] = [(t[0], int(t[1])) for t in (next(it).split() for _ in range(k))]
        elif s == "OBJACOORD":
            for _ in range(int(next(it))):
                j, v = next(it).split()
                d["obja"][int(j)] = float(v)
        elif s == "OBJBCOORD":
            d["objb"] = float(next(it))
        elif s == "ACOORD":
            for _ in range(int(next(it))):
                i, j, v = next(it).split()
                d["a"].append((int(i), int(j), float(v)))
        elif s == "BCOORD":
            for _ in range(int(next(it))):
                i, v = next(it).split()
                d["b"][int(i)] = float(v)
        elif s in ("INT", "PSDVAR", "PSDCON", "FCOORD", "HCOORD", "DCOORD"):
            raise SystemExit("%s: section %s is not checked here" % (path, s))
    return d


def cone_violation(kind, v):
    if kind in ("F",):
        return 0.0
    if kind == "L=":
        return max(abs(t) for t in v)
    if kind == "L+":
        return max(max(0.0, -t) for t in v)
    if kind == "L-":
        return max(max(0.0, t) for t in v)
    if kind == "QR":
        r = 1.0 / math.sqrt(2.0)
        v = [r * (v[0] + v[1]), r * (v[0] - v[1])] + list(v[2:])
        kind = "Q"
    if kind == "Q":
        return max(0.0, math.sqrt(sum(t * t for t in v[1:])) - v[0])
    raise SystemExit("unknown cone %s" % kind)


def main():
    if len(sys.argv) != 3:
        sys.stderr.write("usage: check_cbf_point.py FILE.cbf[.gz] POINT.json\n")
        return 2
    d = parse(sys.argv[1])
    x = json.load(open(sys.argv[2]))["x"]
    if len(x) != d["var_n"]:
        raise SystemExit("point has %d entries, the file %d variables" % (len(x), d["var_n"]))
    m = d.get("con_n", 0)
    row = [d["b"].get(i, 0.0) for i in range(m)]
    big = [abs(d["b"].get(i, 0.0)) for i in range(m)]
    for i, j, v in d["a"]:
        t = v * x[j]
        row[i] += t
        big[i] = max(big[i], abs(t))
    obj = d["objb"] + sum(v * x[j] for j, v in d["obja"].items())
    worst_abs = worst_rel = 0.0
    where = "-"
    for name, blocks, vals, scale in (("VAR", d["var"], x, [abs(t) for t in x]), ("CON", d["con"], row, big)):
        o = 0
        for k, (kind, q) in enumerate(blocks):
            v = vals[o:o + q]
            viol = cone_violation(kind, v)
            rel = viol / (1.0 + max(scale[o:o + q])) if q else 0.0
            if viol > worst_abs:
                worst_abs = viol
            if rel > worst_rel:
                worst_rel = rel
                where = "%s block %d (%s %d)" % (name, k, kind, q)
            o += q
    print("%.17g\t%.3e\t%.3e\t%s" % (obj, worst_abs, worst_rel, where))
    return 0


if __name__ == "__main__":
    sys.exit(main())
