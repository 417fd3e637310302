#!/usr/bin/python3
"""A NETLIB LP in SuiteSparse's LPnetlib MATLAB form (A, b, c, lo, hi, z0: minimize c'x + z0 subject to
A x = b, lo <= x <= hi) written as CBF v3, so that `designer solve-cbf` and bench/socp/run_cblib.sh take it.

Usage: /usr/bin/python3 netlib_mat_to_cbf.py IN.mat OUT.cbf [SOURCE]
  Variables: x free (VAR F n); constraints: A x - b in L= (one row per equality), then x - lo in L+ for
  each finite lower bound and hi - x in L+ for each finite upper bound (|bound| >= 1e20 is LPnetlib's
  infinity, as in the MPS originals); z0 as OBJBCOORD. SOURCE (a line
  of text) goes into the file's header comment. Needs Debian's python3-scipy.
"""
import math
import sys

import scipy.io as sio

INFINITE = 1e20  # LPnetlib writes an absent bound as +-1e20


def finite(v):
    return math.isfinite(v) and abs(v) < INFINITE


def main():
    if len(sys.argv) < 3:
        sys.stderr.write("usage: netlib_mat_to_cbf.py IN.mat OUT.cbf [SOURCE]\n")
        return 2
    src, out = sys.argv[1], sys.argv[2]
    note = sys.argv[3] if len(sys.argv) > 3 else src
    d = sio.loadmat(src)
    for k in ("A", "b", "c", "lo", "hi"):
        if k not in d:
            sys.stderr.write("%s: no '%s' (expected LPnetlib's A, b, c, lo, hi, z0)\n" % (src, k))
            return 2
    A = d["A"].tocoo()
    b = d["b"].ravel()
    c = d["c"].ravel()
    lo = d["lo"].ravel()
    hi = d["hi"].ravel()
    z0 = float(d["z0"].ravel()[0]) if "z0" in d else 0.0
    p, n = A.shape
    if b.size != p or c.size != n or lo.size != n or hi.size != n:
        sys.stderr.write("%s: inconsistent sizes\n" % src)
        return 2
    rows = []  # (row, col, value) of the CBF's A, and the row constants
    bconst = []
    for i, j, v in zip(A.row, A.col, A.data):
        rows.append((int(i), int(j), float(v)))
    bconst.extend((i, -float(b[i])) for i in range(p) if b[i] != 0.0)
    r = p
    nlow = nhigh = 0
    for j in range(n):
        if finite(lo[j]):
            rows.append((r, j, 1.0))
            if lo[j] != 0.0:
                bconst.append((r, -float(lo[j])))
            r += 1
            nlow += 1
    for j in range(n):
        if finite(hi[j]):
            rows.append((r, j, -1.0))
            if hi[j] != 0.0:
                bconst.append((r, float(hi[j])))
            r += 1
            nhigh += 1
    with open(out, "w") as f:
        f.write("# %s\n# converted by bench/socp/netlib_mat_to_cbf.py: min c'x + z0, A x = b, lo <= x <= hi\n" % note)
        f.write("VER\n3\n\nOBJSENSE\nMIN\n\nVAR\n%d 1\nF %d\n\n" % (n, n))
        ncones = (1 if p else 0) + (1 if nlow + nhigh else 0)
        f.write("CON\n%d %d\n" % (r, ncones))
        if p:
            f.write("L= %d\n" % p)
        if nlow + nhigh:
            f.write("L+ %d\n" % (nlow + nhigh))
        f.write("\n")
        obj = [(j, float(c[j])) for j in range(n) if c[j] != 0.0]
        f.write("OBJACOORD\n%d\n" % len(obj))
        for j, v in obj:
            f.write("%d %.17g\n" % (j, v))
        f.write("\n")
        if z0 != 0.0:
            f.write("OBJBCOORD\n%.17g\n\n" % z0)
        f.write("ACOORD\n%d\n" % len(rows))
        for i, j, v in rows:
            f.write("%d %d %.17g\n" % (i, j, v))
        f.write("\n")
        if bconst:
            f.write("BCOORD\n%d\n" % len(bconst))
            for i, v in bconst:
                f.write("%d %.17g\n" % (i, v))
    return 0


if __name__ == "__main__":
    sys.exit(main())
