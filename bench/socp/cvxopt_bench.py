#!/usr/bin/python3
"""CVXOPT (solvers.conelp) on the problems exported by `bench_socp --export DIR`.

Usage: /usr/bin/python3 cvxopt_bench.py DIR TOL REPS MAX_CONES OUT.tsv
Time = wall time of the conelp call (time.perf_counter), cpu = time.process_time of the call, min over REPS; problems with more than MAX_CONES
second-order cones are skipped (CVXOPT loops over cones in Python). Same tolerances as ours/ECOS.
"""
import glob
import os
import sys
import time

import cvxopt
from cvxopt import matrix, solvers, spmatrix


def load(base):
    with open(base + ".dims.txt") as f:
        head = f.readline().split()
        l, nq, m, n = (int(v) for v in head)
        q = [int(f.readline()) for _ in range(nq)]
    I, J, V = [], [], []
    with open(base + ".G.txt") as f:
        for line in f:
            i, j, v = line.split()
            I.append(int(i) - 1)
            J.append(int(j) - 1)
            V.append(float(v))
    G = spmatrix(V, I, J, (m, n))
    h = matrix([float(v) for v in open(base + ".h.txt")])
    c = matrix([float(v) for v in open(base + ".c.txt")])
    return c, G, h, {"l": l, "q": q, "s": []}


def main():
    d, tol, reps, max_cones, out = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
    solvers.options.update({"show_progress": False, "abstol": tol, "reltol": tol, "feastol": tol, "maxiters": 100})
    with open(out, "w") as o:
        o.write("case\ttol\tstatus\titerations\tobjective\ttime_s\tcpu_s\n")
        for dims in sorted(glob.glob(os.path.join(d, "*.dims.txt"))):
            base = dims[: -len(".dims.txt")]
            name = os.path.basename(base)
            c, G, h, cones = load(base)
            if len(cones["q"]) > max_cones:
                o.write(f"{name}\t{tol:g}\tskipped\t0\tnan\tnan\tnan\n")
                print(f"CVXOPT {name}: skipped ({len(cones['q'])} cones > {max_cones})", flush=True)
                o.flush()
                continue
            best, bestcpu, res = float("inf"), float("inf"), None
            for _ in range(reps):
                t0, c0 = time.perf_counter(), time.process_time()
                try:
                    sol = solvers.conelp(c, G, h, cones)
                except (ValueError, ArithmeticError) as e:  # CVXOPT's own numerical failure
                    sol = {"status": f"exception ({e})", "iterations": 0, "x": None}
                t, cpu = time.perf_counter() - t0, time.process_time() - c0
                bestcpu = min(bestcpu, cpu)
                if t < best:
                    best, res = t, sol
            obj = res["primal objective"] if res["x"] is not None else float("nan")
            o.write(f"{name}\t{tol:g}\t{res['status']}\t{res['iterations']}\t{obj:.12f}\t{best:.6f}\t{bestcpu:.6f}\n")
            print(f"CVXOPT {name}: {res['status']}, {res['iterations']} it, {best:.4f} s", flush=True)
            o.flush()


if __name__ == "__main__":
    print("cvxopt", cvxopt.__version__)
    main()
