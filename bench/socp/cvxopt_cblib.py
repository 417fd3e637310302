#!/usr/bin/python3
"""CVXOPT (solvers.conelp, Debian's python3-cvxopt) on one problem exported by `bench_socp_cbf --export`
(BASE.G/h/c/dims.txt, and BASE.A/b/p.txt when it has equality rows). Used by run_cblib.sh.

Usage: /usr/bin/python3 cvxopt_cblib.py BASE TOL
Prints one tab-separated line: status iterations objective(c'x, minimization form) cpu_s
  cpu_s: time.process_time of the conelp call (loading not timed). Status: conelp's ('optimal',
  'primal infeasible', 'dual infeasible', 'unknown'), spaces replaced by '_'; an exception (CVXOPT's
  KKT solver fails on rank-deficient A, for one) is 'error:<type>'.
"""
import os
import sys
import time

from cvxopt import matrix, solvers, spmatrix


def triplets(path, shape):
    I, J, V = [], [], []
    with open(path) as f:
        for line in f:
            i, j, v = line.split()
            I.append(int(i) - 1)
            J.append(int(j) - 1)
            V.append(float(v))
    return spmatrix(V, I, J, shape)


def main():
    base, tol = sys.argv[1], float(sys.argv[2])
    with open(base + ".dims.txt") as f:
        words = f.read().split()
    l, nq, m, n = (int(v) for v in words[:4])
    q = [int(v) for v in words[4:4 + nq]]
    G = triplets(base + ".G.txt", (m, n))
    h = matrix([float(v) for v in open(base + ".h.txt")], (m, 1))
    c = matrix([float(v) for v in open(base + ".c.txt")], (n, 1))
    A, b = None, None
    if os.path.exists(base + ".p.txt"):
        p = int(float(open(base + ".p.txt").read().split()[0]))
        A = triplets(base + ".A.txt", (p, n))
        b = matrix([float(v) for v in open(base + ".b.txt")], (p, 1))
    solvers.options.update({"show_progress": False, "abstol": tol, "reltol": tol, "feastol": tol, "maxiters": 100})
    t0 = time.process_time()
    try:
        sol = solvers.conelp(c, G, h, {"l": l, "q": q, "s": []}, A, b) if A is not None else \
            solvers.conelp(c, G, h, {"l": l, "q": q, "s": []})
    except Exception as e:  # noqa: BLE001 -- reported as the status, the benchmark goes on
        print("error:%s\t-\t-\t%.6f" % (type(e).__name__, time.process_time() - t0))
        return
    cpu = time.process_time() - t0
    obj = sol["primal objective"] if sol["x"] is not None else float("nan")
    print("%s\t%d\t%.17g\t%.6f" % (sol["status"].replace(" ", "_"), sol["iterations"], obj, cpu))


if __name__ == "__main__":
    main()
