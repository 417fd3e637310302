#!/usr/bin/env python3
"""Seeded generator of design-audit cases: OUT/<name>/{scenario.yaml,design.yaml,meta.json}.

usage: gen.py [--out OUT] [--seed N]   (defaults build/design_audit/cases, 777001)

Scenario YAMLs are partial overrides of the twin's defaults (= scenarios/paper_x_axis.yaml); design.yaml
uses the keys of data-formats.md that brute_force.py also reads (gm_db, pm_deg, beta, gershgorin_band).
24 cases: crosstalk strong/weak/asymmetric/dense, axes x y tz z ty, lines at 3-24 Hz, a flexible mode,
delay, loose and tight margins, one meant infeasible, "clean" disturbances where the filter's own
constraints bind. Same seed, same cases.
"""
import argparse
import json
import os
import random

ap = argparse.ArgumentParser(description="seeded design-audit cases")
ap.add_argument("--out", default="build/design_audit/cases", help="directory for the cases (created)")
ap.add_argument("--seed", type=int, default=777001, help="seed of the case generator (written into scenario.yaml)")
args = ap.parse_args()
ROOT, SEED = args.out, args.seed
rng = random.Random(SEED)
BASE_XT = [[1.0, 0.008, 0.005, 0.0, 0.0, 0.0],
           [-0.006, 1.0, 0.007, 0.0, 0.0, 0.0],
           [0.01, -0.012, 1.0, 0.0, 0.0, 0.0],
           [0.0, 0.0, 0.0, 1.0, 0.009, -0.011],
           [0.0, 0.005, 0.0, 0.015, 1.0, -0.005],
           [-0.007, 0.0, 0.0, 0.006, 0.008, 1.0]]


def rand_xt(scale, density=1.0, blocks=False):
    m = [[0.0] * 6 for _ in range(6)]
    for i in range(6):
        for j in range(6):
            if i == j:
                m[i][j] = 1.0
            elif blocks and ((i < 3) != (j < 3)):
                m[i][j] = 0.0
            elif rng.random() < density:
                m[i][j] = round(rng.uniform(-scale, scale), 4)
    return m


def u(a, b, nd=2):
    return round(rng.uniform(a, b), nd)


cases = []


def case(name, axis, scen, design, note):
    cases.append((name, axis, scen, design, note))


# 1 weak random crosstalk, x, moderate margins
case("c01_weak_xt_x", "x", {"plant": {"sensor_crosstalk": rand_xt(0.003)}},
     {"gm_db": u(4.5, 5.5), "pm_deg": u(22, 28), "beta": u(2.2, 2.8)}, "weak crosstalk")
# 2 strong symmetric x-y-tz crosstalk
s = u(0.45, 0.6)
xt = [r[:] for r in BASE_XT]
xt[0][1] = xt[1][0] = s
xt[0][2] = xt[2][0] = round(s * 0.7, 3)
case("c02_strong_sym_x", "x", {"plant": {"sensor_crosstalk": xt}}, {"gm_db": 4.0, "pm_deg": 20.0, "beta": 2.0},
     "strong symmetric x-y-tz")
# 3 asymmetric: x row large (x sees y, tz), column small
xt = [r[:] for r in BASE_XT]
xt[0][1], xt[0][2] = u(0.5, 0.7), u(0.3, 0.5)
case("c03_asym_row_x", "x", {"plant": {"sensor_crosstalk": xt}}, {"gm_db": u(3.5, 4.5), "pm_deg": u(18, 24), "beta": u(1.6, 2.0)},
     "asym row x")
# 4 asymmetric transpose: x column large (y, tz see x)
xt = [r[:] for r in BASE_XT]
xt[1][0], xt[2][0] = u(0.5, 0.7), u(0.3, 0.5)
case("c04_asym_col_x", "x", {"plant": {"sensor_crosstalk": xt}}, {"gm_db": u(3.5, 4.5), "pm_deg": u(18, 24), "beta": u(1.6, 2.0)},
     "asym column x")
# 5 y axis, strong cogging on y, medium crosstalk
case("c05_y_cogging", "y", {"plant": {"sensor_crosstalk": rand_xt(0.08, blocks=True)},
                            "disturbances": {"cogging": {"coupling": [0.2, 1.0, 0.01, 0.0, 0.0, 0.0]}}},
     {"gm_db": u(5.5, 6.5), "pm_deg": u(28, 32), "beta": u(2.5, 3.0)}, "y axis, cogging on y")
# 6 tz axis, cogging torque on tz
case("c06_tz_axis", "tz", {"plant": {"sensor_crosstalk": rand_xt(0.05, blocks=True)},
                           "disturbances": {"cogging": {"coupling": [1.0, 0.05, 0.3, 0.0, 0.0, 0.0]}}},
     {"gm_db": 4.0, "pm_deg": 20.0, "beta": 3.0}, "tz axis")
# 7 z axis, beam mode / band into z, loose margins
case("c07_z_axis_loose", "z", {"disturbances": {"gravity_canceller": {"mode_coupling": [1.0, 0.1, 0.01, 1.0, 0.02, 0.02],
                                                                       "mode_force_amplitude_N": 1.0}}},
     {"gm_db": 3.0, "pm_deg": 15.0, "beta": 1.5}, "z axis, loose margins")
# 8 cogging line at ~15 Hz (pitch 6.67 mm)
case("c08_peak15Hz", "x", {"disturbances": {"cogging": {"pitch_m": round(0.1 / u(14.5, 15.5), 6), "amplitude_N": 0.6}}},
     {"gm_db": 4.0, "pm_deg": 20.0, "beta": 2.0}, "line ~15 Hz")
# 9 cogging line at ~24 Hz, near the 30 Hz crossover
case("c09_peak24Hz", "x", {"disturbances": {"cogging": {"pitch_m": round(0.1 / u(23.5, 24.5), 6), "amplitude_N": 1.0}}},
     {"gm_db": u(4.5, 5.5), "pm_deg": u(24, 30), "beta": 2.0}, "line ~24 Hz near crossover")
# 10 low line at ~3 Hz, beta 4
case("c10_peak3Hz_beta4", "x", {"scan": {"velocity_m_s": 0.05}, "disturbances": {"cogging": {"pitch_m": round(0.05 / u(2.9, 3.1), 6), "amplitude_N": 0.8}}},
     {"gm_db": 4.0, "pm_deg": 20.0, "beta": 4.0}, "line ~3 Hz, beta 4")
# 11 flexible x mode at ~75 Hz, lightly damped, no notch there
modes = [{"freq_hz": u(70, 80), "damping": 0.01, "modal_gain": 0.0002,
          "shape_in": [1.0, 0.02, 0.0, 0.0, 0.0, 0.03], "shape_out": [1.0, 0.0, 0.01, 0.0, 0.0, 0.025]},
         {"freq_hz": 140.0, "damping": 0.02, "modal_gain": 0.0006,
          "shape_in": [0.015, 1.0, 0.0, 0.0, 0.03, 0.0], "shape_out": [0.0, 1.0, 0.015, 0.0, 0.02, 0.0]}]
case("c11_flexmode75", "x", {"plant": {"modes": modes}}, {"gm_db": u(5, 7), "pm_deg": u(25, 35), "beta": 2.0},
     "x flexible mode ~75 Hz")
# 12 larger delay, tighter pm
case("c12_delay", "x", {"plant": {"delay_s": 0.0007}}, {"gm_db": 6.0, "pm_deg": 30.0, "beta": 2.0}, "delay 0.7 ms")
# 13 meant infeasible: big delay + 8 dB / 45 deg
case("c13_infeasible", "x", {"plant": {"delay_s": 0.0008}}, {"gm_db": 8.0, "pm_deg": 45.0, "beta": 2.0}, "meant infeasible")
# 14 nearly infeasible: default plant (plain PM ~52 deg), pm 45 deg
case("c14_near_infeasible", "x", {}, {"gm_db": 6.0, "pm_deg": 45.0, "beta": 2.0}, "nearly infeasible pm 45")
# 15 strong crosstalk, wide Gershgorin band, beta 1.5
xt = [r[:] for r in BASE_XT]
xt[0][1], xt[1][0], xt[0][2], xt[2][0] = 0.45, 0.4, 0.3, 0.35
case("c15_xt_wideband", "x", {"plant": {"sensor_crosstalk": xt}},
     {"gm_db": 4.0, "pm_deg": 20.0, "beta": 1.5, "gershgorin_band": [0.3, 3.0]}, "strong xt, band [0.3,3]")
# 16 dense random crosstalk +-0.2 all axes
case("c16_dense_xt", "x", {"plant": {"sensor_crosstalk": rand_xt(0.2)}},
     {"gm_db": u(3, 8), "pm_deg": u(15, 40), "beta": u(1.5, 4)}, "dense random xt 0.2")
# 17 lower x bandwidth 20 Hz, strong beam mode at ~8.5 Hz
case("c17_bw20_beam", "x", {"controller": {"x": {"bandwidth_hz": 20.0}},
                            "disturbances": {"gravity_canceller": {"mode_freq_hz": u(8, 9), "mode_force_amplitude_N": 2.0}}},
     {"gm_db": 4.0, "pm_deg": 25.0, "beta": 2.0}, "bw 20 Hz, beam mode")
# 18 ty axis, random block crosstalk
case("c18_ty_axis", "ty", {"plant": {"sensor_crosstalk": rand_xt(0.15, blocks=True)},
                           "disturbances": {"gravity_canceller": {"mode_coupling": [1.0, 0.1, 0.01, 0.3, 0.02, 0.5]}}},
     {"gm_db": u(3, 6), "pm_deg": u(15, 30), "beta": u(1.5, 3)}, "ty axis")
# 19 two close lines: cogging 6.54 and beam mode at ~7.0 Hz
case("c19_close_lines", "x", {"disturbances": {"gravity_canceller": {"mode_freq_hz": 7.0, "mode_force_amplitude_N": 1.2}}},
     {"gm_db": 4.0, "pm_deg": 20.0, "beta": 2.0}, "close lines 6.54 / 7.0 Hz")
# 20 strong crosstalk + tight margins
xt = [r[:] for r in BASE_XT]
xt[0][1], xt[1][0], xt[0][2], xt[2][0] = 0.5, 0.5, 0.35, 0.35
case("c20_xt_tight", "x", {"plant": {"sensor_crosstalk": xt}}, {"gm_db": 6.0, "pm_deg": 35.0, "beta": u(2.5, 3.5)},
     "strong xt + tight margins")


# 21-24: "clean" disturbance (beam mode and band weak) so the filter's own constraints bind
CLEAN = {"gravity_canceller": {"mode_force_amplitude_N": 0.03, "band_force_rms_N": 0.02},
         "ground": {"broadband_force_rms_N": 0.02}}
xt = [r[:] for r in BASE_XT]
xt[0][1], xt[1][0], xt[0][2], xt[2][0] = u(0.4, 0.5), u(0.4, 0.5), u(0.25, 0.35), u(0.25, 0.35)
case("c21_clean_strong_xt", "x", {"plant": {"sensor_crosstalk": xt}, "disturbances": CLEAN},
     {"gm_db": 4.0, "pm_deg": 20.0, "beta": 2.0}, "clean dist, strong xt")
case("c22_clean_tight", "x", {"disturbances": CLEAN}, {"gm_db": u(6.5, 7.5), "pm_deg": u(38, 42), "beta": u(1.5, 2.5)},
     "clean dist, tight margins")
case("c23_clean_y_xt", "y", {"plant": {"sensor_crosstalk": rand_xt(0.3, blocks=True)},
                             "disturbances": dict(CLEAN, cogging={"coupling": [0.2, 1.0, 0.01, 0.0, 0.0, 0.0]})},
     {"gm_db": u(3, 5), "pm_deg": u(15, 25), "beta": u(2, 3)}, "clean dist, y, random xt 0.3")
case("c24_clean_peak12_xt", "x", {"plant": {"sensor_crosstalk": rand_xt(0.25, blocks=True)},
                                  "disturbances": dict(CLEAN, cogging={"pitch_m": round(0.1 / u(11.5, 12.5), 6)})},
     {"gm_db": 4.0, "pm_deg": 20.0, "beta": 3.0}, "clean dist, line ~12 Hz, xt 0.25")

os.makedirs(ROOT, exist_ok=True)
for name, axis, scen, design, note in cases:
    d = os.path.join(ROOT, name)
    os.makedirs(d, exist_ok=True)
    doc = {"name": name, "seed": 20240613 + len(name), "control_rate_hz": 10000.0}
    doc.update(scen)
    open(os.path.join(d, "scenario.yaml"), "w").write("# generated by tools/design_audit/gen.py seed %d (JSON is YAML)\n" % SEED + json.dumps(doc, indent=1) + "\n")
    open(os.path.join(d, "design.yaml"), "w").write("".join(
        "%s: %s\n" % (k, json.dumps(v)) for k, v in design.items()))
    json.dump({"name": name, "axis": axis, "design": design, "note": note, "scenario": scen},
              open(os.path.join(d, "meta.json"), "w"), indent=1)
print(len(cases), "cases in", ROOT)
