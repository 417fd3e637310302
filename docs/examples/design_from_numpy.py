#!/usr/bin/env python3
"""ScanTwin from Python, notebook style: design a peak filter from numpy arrays, compare our SOCP
solver with CVXOPT on the design's own subproblems, plot a run loaded from run.mat.

    PYTHONPATH=build/python /usr/bin/python3 docs/examples/design_from_numpy.py \
        --data tests/data/public_paperlike --run-mat RUN/run.mat --out example_out

Run by ctest (docs_example_python) on the public case and on the run.mat of the interop test's
`twin run`. Every cell prints what it found; the script exits 1 if a check it makes fails.
"""
import argparse
import pathlib
import time

import numpy as np

import scantwin

ap = argparse.ArgumentParser()
ap.add_argument("--data", required=True, help="a folder with plant.csv, controller.csv, errors.csv")
ap.add_argument("--run-mat", required=True, help="run.mat of a `twin run`")
ap.add_argument("--out", required=True, help="folder for the PNG and the exported subproblems")
args = ap.parse_args()
data, out = pathlib.Path(args.data), pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# %% 1. The data as plain numpy arrays (as a user has them from an FRF analyser and a logging run).
# plant.csv: freq_hz, then P_<out>_<in>_re / _im; controller.csv: C_<axis>_re / _im; errors.csv:
# t_s, region, x y tz z tx ty. Read here with numpy alone, not with scantwin's readers.
AX = scantwin.AXES
def read_csv(path):
    """A CSV with `# key: value` lines before its header, as a numpy structured array."""
    with open(path) as f:
        skip = next(i for i, line in enumerate(f) if not line.startswith("#"))
    return np.genfromtxt(path, delimiter=",", names=True, skip_header=skip)


plant, ctrl, err = (read_csv(data / n) for n in ("plant.csv", "controller.csv", "errors.csv"))
freq_hz = plant["freq_hz"]
P = np.empty((freq_hz.size, 6, 6), complex)  # P[k, out, in], count per N (N m)
for o, a in enumerate(AX):
    for i, b in enumerate(AX):
        P[:, o, i] = plant["P_%s_%s_re" % (a, b)] + 1j * plant["P_%s_%s_im" % (a, b)]
C = np.stack([ctrl["C_%s_re" % a] + 1j * ctrl["C_%s_im" % a] for a in AX], axis=1)  # (N, 6)
regions = [np.stack([err[a][err["region"] == r] for a in AX], axis=1) for r in np.unique(err["region"])]
fs = 1.0 / np.median(np.diff(err["t_s"][err["region"] == 1]))
print("data: %d FRF points %.3g..%.3g Hz, %d regions of %s samples at %.0f Hz"
      % (freq_hz.size, freq_hz[0], freq_hz[-1], len(regions), [len(r) for r in regions], fs))

# %% 2. Design the x-axis peak filter (the paper's settings; alpha bracket in this data's units).
t = time.perf_counter()
r = scantwin.design(freq_hz, P, C, regions, fs=fs, axis="x", gm_db=4.0, pm_deg=20.0, beta=2.0,
                    alpha_min=0.01, alpha_max=1.0, export_cbf=out / "cbf")
print("design (%.2f s): %s" % (time.perf_counter() - t, r.brief_report))
print("filter: f = %.4f Hz, rho = %.5f, eta = %.5f; alpha = %.6g 1/count" % (r.filter.f_hz, r.filter.rho,
                                                                                 r.filter.eta, r.alpha))
print("binding constraints:", ", ".join("%s at %.2f Hz" % (b["constraint"], b["f_hz"]) for b in r.binding))
print("eq. 29 x RMS: %.2f -> %.2f count; gain margin %.2f dB, phase margin %.1f deg"
      % (*r.prediction["x"], r.margins["gain_margin_db"], r.margins["phase_margin_deg"]))
ok = r.feasible and r.prediction["x"][1] < 0.5 * r.prediction["x"][0]

# %% 3. Our SOCP solver against CVXOPT on this design's own subproblems (one CBF per CCP step).
from cvxopt import matrix, solvers, spmatrix  # noqa: E402

solvers.options.update(show_progress=False, abstol=1e-8, reltol=1e-8, feastol=1e-8)


def cvx(M):
    M = M.tocoo()
    return spmatrix(M.data.tolist(), M.row.tolist(), M.col.tolist(), M.shape)


files = sorted((out / "cbf").glob("*.cbf"))
worst, ours_s, theirs_s, agree, cvxopt_failed = 0.0, 0.0, 0.0, 0, []
for f in files:  # every SOCP of the design
    p = scantwin.socp.read_cbf(f)
    s = scantwin.socp.solve(p["c"], p["G"], p["h"], p["dims"], feastol=1e-8)
    ours_s += s.solve_time_s
    t = time.perf_counter()
    try:
        ref = solvers.conelp(matrix(p["c"]), cvx(p["G"]), matrix(p["h"]),
                             {"l": p["dims"]["l"], "q": p["dims"]["q"], "s": []})
    except (ValueError, ArithmeticError) as e:  # CVXOPT's own failure, not a verdict on the problem
        cvxopt_failed.append("%s (%s; ours: %s)" % (f.name, e, s.status))
        continue
    finally:
        theirs_s += time.perf_counter() - t
    same = {"optimal": "solved", "primal infeasible": "primal_infeasible"}.get(ref["status"]) == s.status
    if same and s.status == "solved":
        worst = max(worst, abs(s.primal_objective - ref["primal objective"]) / max(1.0, abs(ref["primal objective"])))
    agree += same
    if not same:
        print("  %s: ours %s, CVXOPT %s" % (f.name, s.status, ref["status"]))
print("SOCP: %d subproblems (%d variables, %d cones each): %d same verdict as CVXOPT, largest relative objective "
      "difference %.2g; CVXOPT failed on %d: %s" % (len(files), p["c"].size, len(p["dims"]["q"]), agree, worst,
                                                   len(cvxopt_failed), "; ".join(cvxopt_failed) or "-"))
print("SOCP: solve time ours %.1f ms, CVXOPT %.1f ms (ratio %.1f)" % (1e3 * ours_s, 1e3 * theirs_s, theirs_s / ours_s))
ok = ok and worst < 1e-6 and agree + len(cvxopt_failed) == len(files) and agree >= len(files) - 3

# %% 4. A run of the distributed twin, from run.mat (MAT v7.3: scantwin.load_mat reads it with h5py).
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

run = scantwin.load_mat(args.run_mat)
x = AX.index("x")
fig, ax = plt.subplots(2, 2, figsize=(12, 8))
a = ax[0, 0]
a.loglog(run["freq_hz"].ravel(), np.abs(run["P"][x, x, :]), label="|P_x_x| (count/N)")
a.loglog(run["freq_hz"].ravel(), np.abs(run["C"][x, :]), label="|C_x| (N/count)")
a.set_xlabel("frequency (Hz)"); a.legend(); a.set_title("FRF the twin identified")
for key, style in (("errors_before", "C3"), ("errors_after", "C0")):
    e = run[key]
    sel = e["region"].ravel() == e["regions"].ravel()[0]
    ax[0, 1].plot(e["t_s"].ravel()[sel], e["e"][sel, x], style, lw=0.6,
                  label="%s (scan %s)" % (key, e["metadata"]["scan_id"]))
ax[0, 1].set_xlabel("t (s)"); ax[0, 1].set_ylabel("x error (count)"); ax[0, 1].legend()
ax[0, 1].set_title("region %d, before and after the filter" % run["errors_before"]["regions"].ravel()[0])
rms = run["rms"]
whole = rms["region"].ravel() == 0
ax[1, 0].bar(rms["scan_id"].ravel()[whole], rms["x"].ravel()[whole],
             color=["C0" if d > 0 else "C3" for d in rms["design_id"].ravel()[whole]])
ax[1, 0].set_xlabel("scan"); ax[1, 0].set_ylabel("x RMS (count)"); ax[1, 0].set_title("RMS per scan (blue: filter on)")
flt = run["filters"]
ax[1, 1].axis("off")
ax[1, 1].text(0, 1, "filter sets\n" + "\n".join(
    "design %d (%s) axis %s: omega %.3f rad/s, rho %.4g, eta %.4g, eq. 29 %.2f -> %.2f" % (
        d, who, axn, o, rh, et, pw, pwi) for d, who, axn, o, rh, et, pw, pwi in zip(
        flt["design_id"].ravel(), flt["designer"], flt["axis"], flt["omega_rad_s"].ravel(), flt["rho"].ravel(),
        flt["eta"].ravel(), flt["predicted_without"].ravel(), flt["predicted_with"].ravel())) +
    "\n\nevents\n" + "\n".join("%8.3f s %-9s %s" % (t, p, ev) for t, p, ev in zip(
        run["events"]["t_s"].ravel(), run["events"]["process"], run["events"]["event"]) if ev != "info"),
    va="top", family="monospace", fontsize=7)
fig.suptitle(run["title"])
fig.tight_layout()
png = out / "run.png"
fig.savefig(png, dpi=80)
before = rms["x"].ravel()[whole & (rms["design_id"].ravel() == 0)]
after = rms["x"].ravel()[whole & (rms["design_id"].ravel() > 0)]
print("run: %s; x RMS per scan without filter %s, with %s count; plot %s"
      % (run["title"], np.round(before, 2), np.round(after, 2), png))
ok = ok and png.stat().st_size > 10000 and after.size > 0 and after.max() < before.min()
print("example: all checks hold" if ok else "example: a check FAILED")
raise SystemExit(0 if ok else 1)
