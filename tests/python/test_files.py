# The readers/writers, scantwin.simulate and the MAT files, against independent readers: the CLI's
# own files (stage_sim export), h5py for MAT v7.3, Python's csv module for the monitor's tables.
import csv
import json
import subprocess

import h5py
import numpy as np
import pytest

import scantwin
from conftest import DATA, PUBLIC


def test_round_trip_is_exact(tmp_path, public):
    plant, ctrl, err = public
    scantwin.write_plant_csv(tmp_path / "p.csv", plant.freq_hz, plant.values, {"source": "test"})
    back = scantwin.read_plant_csv(tmp_path / "p.csv")
    assert np.array_equal(back.freq_hz, plant.freq_hz) and np.array_equal(back.values, plant.values)
    assert back.metadata["source"] == "test"
    scantwin.write_controller_csv(tmp_path / "c.csv", ctrl.freq_hz, ctrl.values)
    assert np.array_equal(scantwin.read_controller_csv(tmp_path / "c.csv").values, ctrl.values)
    scantwin.write_errors_csv(tmp_path / "e.csv", err)
    e2 = scantwin.read_errors_csv(tmp_path / "e.csv")
    assert len(e2.regions) == 4
    for a, b in zip(err.regions, e2.regions):
        assert a.region == b.region and np.array_equal(a.e, b.e) and np.array_equal(a.t_s, b.t_s)
    d = scantwin.read_disturbance_csv(PUBLIC / "disturbance.csv")
    scantwin.write_disturbance_csv(tmp_path / "d.csv", d.freq_hz, d.values)
    assert np.array_equal(scantwin.read_disturbance_csv(tmp_path / "d.csv").values, d.values)


def test_reader_values_equal_python_csv(public):
    plant, _, err = public
    rows = [r for r in csv.reader(l for l in open(PUBLIC / "plant.csv") if not l.startswith("#"))]
    head = rows[0]
    k = 17
    row = dict(zip(head, rows[1 + k]))
    assert float(row["freq_hz"]) == plant.freq_hz[k]
    assert complex(float(row["P_y_x_re"]), float(row["P_y_x_im"])) == plant.values[k, 1, 0]
    rows = [r for r in csv.reader(l for l in open(PUBLIC / "errors.csv") if not l.startswith("#"))]
    assert float(rows[1][rows[0].index("tz")]) == err.regions[0].e[0, 2]


def test_bad_file_raises_file_and_line(tmp_path):
    f = tmp_path / "plant.csv"
    text = (PUBLIC / "plant.csv").read_text().splitlines()
    hdr = next(i for i, l in enumerate(text) if not l.startswith("#"))
    text[hdr + 3] = text[hdr + 3].replace(",", ",nan,", 1).rsplit(",", 1)[0]
    f.write_text("\n".join(text) + "\n")
    with pytest.raises(ValueError, match=r"plant\.csv:%d: " % (hdr + 4)):
        scantwin.read_plant_csv(f)
    with pytest.raises(ValueError, match="cannot open|No such"):
        scantwin.read_errors_csv(tmp_path / "missing.csv")


def test_simulate_equals_stage_sim_export(tmp_path, stage_sim_exe):
    scenario = DATA / "dds" / "short_scenario.yaml"
    out = tmp_path / "export"
    p = subprocess.run([str(stage_sim_exe), "export", "--scenario", str(scenario), "--out", str(out), "--quiet"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    s = scantwin.simulate(scenario)
    plant = scantwin.read_plant_csv(out / "plant.csv")
    model = scantwin.read_plant_csv(out / "plant_model.csv")
    ctrl = scantwin.read_controller_csv(out / "controller.csv")
    err = scantwin.read_errors_csv(out / "errors.csv")
    # Same seed, same code path: bit for bit (the CSVs print %.17g).
    assert np.array_equal(s.freq_hz, plant.freq_hz)
    assert np.array_equal(s.P, plant.values) and np.array_equal(s.P_model, model.values)
    assert np.array_equal(s.C, ctrl.values)
    assert [r.region for r in s.errors.regions] == [r.region for r in err.regions]
    for a, b in zip(s.errors.regions, err.regions):
        assert np.array_equal(a.e, b.e)
    assert s.fs == float(err.metadata["record_rate_hz"])


def test_bad_scenario_raises_file_and_line(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("seed: 1\ncontrol_rate_hz: 8000\nno_such_key: 3\n")
    with pytest.raises(ValueError, match=r"s\.yaml:3: .*no_such_key"):
        scantwin.simulate(f)


def h5str(f, ds):
    return "".join(chr(c) for c in ds[()].ravel())


def test_design_mat_holds_the_inputs_and_filter_json(tmp_path, designer_exe, public):
    plant, ctrl, err = public
    out, mat = tmp_path / "filter.json", tmp_path / "design.mat"
    p = subprocess.run([str(designer_exe), "design", "--plant", str(PUBLIC / "plant.csv"), "--controller",
                        str(PUBLIC / "controller.csv"), "--errors", str(PUBLIC / "errors.csv"), "--disturbance",
                        str(PUBLIC / "disturbance.csv"), "--axis", "x", "--config", str(PUBLIC / "design.yaml"),
                        "--out", str(out), "--mat", str(mat), "--report", "none"], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    fj = json.loads(out.read_text())
    with h5py.File(mat, "r") as f:  # h5py: an independent reader of MAT v7.3
        assert f["P"].attrs["MATLAB_class"] == b"double"
        P = f["P"][()]  # HDF5 order: (N, 6, 6) of MATLAB's 6 x 6 x N, P[k, in, out]
        assert P.shape == (1000, 6, 6)
        assert np.array_equal(P["real"] + 1j * P["imag"], np.swapaxes(plant.values, 1, 2))
        C = f["C"][()]
        assert np.array_equal(C["real"] + 1j * C["imag"], ctrl.values)
        assert np.array_equal(f["freq_hz"][()].ravel(), plant.freq_hz)
        e = f["errors"]["e"][()]  # (6, n) in HDF5 = MATLAB n x 6
        assert np.array_equal(e.T, np.vstack(err.arrays))
        assert np.array_equal(f["errors"]["region"][()].ravel(),
                              np.concatenate([[r.region] * len(r.t_s) for r in err.regions]))
        d = scantwin.read_disturbance_csv(PUBLIC / "disturbance.csv")
        assert np.array_equal(f["d"][()], d.values)
        assert f["result"]["alpha"][()].item() == fj["alpha"]
        assert f["result"]["rho"][()].item() == fj["rho"]
        assert h5str(f, f["result"]["status"]) == fj["status"]
        assert f["result"]["predicted_rms"]["x"]["with"][()].item() == fj["predicted_rms"]["x"]["with"]
        assert h5str(f, f["axis"]) == "x"
    # scantwin.load_mat gives MATLAB's dims back
    m = scantwin.load_mat(mat)
    assert m["P"].shape == (6, 6, 1000) and np.array_equal(m["P"][:, :, 5], plant.values[5])
    assert m["axes"] == list(scantwin.AXES)


def test_design_mat_path_is_checked_like_the_other_outputs(tmp_path, designer_exe):
    p = subprocess.run([str(designer_exe), "design", "--plant", str(PUBLIC / "plant.csv"), "--controller",
                        str(PUBLIC / "controller.csv"), "--errors", str(PUBLIC / "errors.csv"), "--axis", "x",
                        "--out", str(tmp_path / "f.json"), "--mat", str(PUBLIC / "plant.csv")],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "--mat" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "f.json").exists()


def write_report_folder(d, public):
    """A report folder as the monitor writes it (monitor/node write_report)."""
    plant, ctrl, err = public
    d.mkdir()
    scantwin.write_plant_csv(d / "plant.csv", plant.freq_hz, plant.values)
    scantwin.write_controller_csv(d / "controller.csv", ctrl.freq_hz, ctrl.values)
    scantwin.write_errors_csv(d / "errors_before.csv", err, metadata={"scan_id": "2", "design_id": "0"})
    after = scantwin.ErrorRecord([r._replace(e=r.e * 0.25) for r in err.regions], {})
    scantwin.write_errors_csv(d / "errors_after.csv", after, metadata={"scan_id": "3", "design_id": "1"})
    (d / "filter.json").write_text(json.dumps({"axis": "x", "omega_rad_s": 41.0, "rho": 0.6, "eta": 0.05,
                                               "alpha": 0.06, "feasible": True, "design_id": 1}))
    (d / "filters.csv").write_text(
        "design_id,designer,based_on_scan,axis,index,omega_rad_s,rho,eta,alpha,predicted_without,predicted_with\n"
        '1,"designer",1,x,0,41.0896,1,2.5246e-05,0.18171,69.3346,10.9759\n'
        '2,"designer",3,x,0,41.5,0.9,3e-05,0.2,11.0,9.5\n')
    (d / "rms_scans.csv").write_text(
        "# RMS tracking error per scan (region 0) and per region, count\n"
        "scan_id,design_id,region,samples,x,y,tz,z,tx,ty\n"
        "1,0,0,96000,69.33,21.06,2.24,34.01,7.55,5.30\n1,0,1,24000,54.16,20.80,2.03,28.44,6.60,4.72\n")
    (d / "rms_before_after.csv").write_text(
        "from_design,to_design,axis,before,after,change_pct,predicted_without,predicted_with\n0,1,x,68.4,10.2,-84.9,,\n")
    (d / "events.csv").write_text('t_s,process,event,scan_id,design_id,text\n0.0001,"monitor",info,0,0,"starting"\n'
                                  '4.26,"stage_sim",filter_accepted,0,1,"accepted set 1 (x: omega 41.09 rad/s, rho 1)"\n')
    (d / "rejected.csv").write_text("t_s,process,design_id,reason\n")
    return plant, ctrl, err, after


def test_run_mat_equals_the_report_folder(tmp_path, public):
    d = tmp_path / "report"
    plant, ctrl, err, after = write_report_folder(d, public)
    msg = scantwin.write_run_mat(d, tmp_path / "run.mat", "test run")
    assert "run.mat" in msg
    m = scantwin.load_mat(tmp_path / "run.mat")
    assert m["format"] == "scantwin run.mat v1" and m["title"] == "test run"
    assert np.array_equal(m["freq_hz"].ravel(), plant.freq_hz)
    assert np.array_equal(np.moveaxis(m["P"], 2, 0), plant.values)
    assert np.array_equal(m["C"].T, ctrl.values)
    assert np.array_equal(m["errors_before"]["e"], np.vstack(err.arrays))
    assert np.array_equal(m["errors_after"]["e"], np.vstack(after.arrays))
    assert m["errors_after"]["metadata"]["scan_id"] == "3"
    assert np.array_equal(m["errors_before"]["regions"].ravel(), [1, 2, 3, 4])
    with open(d / "filters.csv") as f:
        rows = list(csv.DictReader(f))
    assert m["filters"]["designer"] == ["designer", "designer"]
    assert np.array_equal(m["filters"]["omega_rad_s"].ravel(), [float(r["omega_rad_s"]) for r in rows])
    assert m["rms"]["x"].ravel().tolist() == [69.33, 54.16]
    assert np.isnan(m["rms_change"]["predicted_with"]).all()
    assert m["events"]["text"][1] == "accepted set 1 (x: omega 41.09 rad/s, rho 1)"
    assert m["events"]["event"] == ["info", "filter_accepted"]
    assert m["rejected"]["reason"].size == 0
    assert m["filter"]["rho"].item() == 0.6


def test_run_mat_bad_table_is_a_message_and_no_file(tmp_path, public):
    d = tmp_path / "report"
    write_report_folder(d, public)
    (d / "events.csv").write_text('t_s,process,event\n0.1,"monitor,info\n')
    with pytest.raises(ValueError, match=r"events\.csv:2: unterminated"):
        scantwin.write_run_mat(d, tmp_path / "run.mat")
    assert not (tmp_path / "run.mat").exists()
    assert not list(tmp_path.glob(".run.mat*"))
