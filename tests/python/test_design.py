# scantwin.design against the `designer design` CLI on the same data (the CLI is the reference: an
# independent path from CSV files through the strict readers), and its errors.
import json
import re
import subprocess

import numpy as np
import pytest

import scantwin
from conftest import PUBLIC


def run_cli(designer_exe, tmp_path, *args, plant=PUBLIC / "plant.csv", errors=PUBLIC / "errors.csv", config=None,
            report="full", axis="x"):
    out = tmp_path / "filter.json"
    cmd = [str(designer_exe), "design", "--plant", str(plant), "--controller", str(PUBLIC / "controller.csv"),
           "--errors", str(errors), "--axis", axis, "--out", str(out), "--report", report, *args]
    if config is not None:
        cmd += ["--config", str(config)]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    return p, (out.read_text() if out.exists() else None)


def without_times(j):
    """filter.json without what depends on the clock (wall times: timings_s, time_s)."""
    if isinstance(j, dict):
        return {k: without_times(v) for k, v in j.items() if k not in ("timings_s", "time_s")}
    if isinstance(j, list):
        return [without_times(v) for v in j]
    return j


def no_ms(text):
    """The report without its wall times (the timings line, "N ms")."""
    text = "\n".join(l for l in text.splitlines() if not l.startswith("timings "))
    return re.sub(r"[0-9.]+ ms", "<t> ms", text)


@pytest.fixture(scope="module")
def cli_public(designer_exe, tmp_path_factory):
    p, text = run_cli(designer_exe, tmp_path_factory.mktemp("cli"), config=PUBLIC / "design.yaml")
    assert p.returncode == 0, p.stderr
    return p.stdout, text


@pytest.fixture(scope="module")
def py_public(public):
    plant, ctrl, err = public
    # The ErrorRecord as read (its per-region sample periods from the file's time stamps, as the CLI has them)
    return scantwin.design(plant.freq_hz, plant.values, ctrl.values, err, axis="x", config=PUBLIC / "design.yaml")


def test_design_equals_the_cli_on_the_public_case(cli_public, py_public):
    stdout, text = cli_public
    cli = json.loads(text)
    assert without_times(json.loads(py_public.to_json())) == without_times(cli)
    # same text layout as filter.json (indent 2, newline at the end), apart from the clock's numbers
    assert len(py_public.to_json().splitlines()) == len(text.splitlines())
    assert no_ms(py_public.full_report) == no_ms(stdout)


def test_result_fields_are_filter_json(cli_public, py_public):
    cli = json.loads(cli_public[1])
    r = py_public
    assert r.feasible and r.status == cli["status"] == "feasible" and r.reason == ""
    assert r.filter == (cli["omega_rad_s"], cli["rho"], cli["eta"])
    assert r.alpha == cli["alpha"]
    assert r.prediction["x"] == (cli["predicted_rms"]["x"]["without"], cli["predicted_rms"]["x"]["with"])
    assert {b["constraint"] for b in r.binding} == {a["constraint"] for a in cli["active_constraints"]}
    assert r.margins == cli["margins"]
    # The README's reference (eq. 29 without: 98.57 count; the paper's CCP reaches 0.9965 alpha*).
    assert abs(r.prediction["x"][0] - 98.57) < 0.01
    assert r.alpha >= 0.97 * 0.0648491


def test_options_as_keywords_equal_the_config_file(public, py_public):
    plant, ctrl, err = public
    r = scantwin.design(plant.freq_hz, plant.values, ctrl.values, err, axis="x",
                        gm_db=4.0, pm_deg=20.0, beta=2.0, rho_ini=0.01, eta_ini=0.001, alpha_min=0.01,
                        alpha_max=1.0, alpha_stop_ratio=1.01, gershgorin_band=[0.5, 2.0])
    assert without_times(r.json) == without_times(py_public.json)


def test_python_control_axis_order_and_diagonal_controller(public, py_public):
    plant, ctrl, err = public
    P_ion = np.moveaxis(plant.values, 0, 2)  # python-control's (outputs, inputs, N)
    assert P_ion.shape == (6, 6, 1000)
    C_diag = np.zeros((1000, 6, 6), complex)
    C_diag[:, range(6), range(6)] = ctrl.values
    r = scantwin.design(plant.freq_hz, P_ion, C_diag, err, axis="x", config=PUBLIC / "design.yaml")
    assert without_times(r.json) == without_times(py_public.json)


def test_plain_arrays_and_a_sample_rate(public, py_public):
    # Arrays at fs = 2000 Hz have the sample period 1/fs = 0.0005 s; the file's time stamps give
    # 0.0004999999999999998 s for two regions (1 ulp): the design moves by rounding only.
    plant, ctrl, err = public
    assert {r.sample_period_s for r in err.regions} == {0.0005, 0.0004999999999999998}
    r = scantwin.design(plant.freq_hz, plant.values, ctrl.values, err.arrays, fs=2000.0, axis="x",
                        config=PUBLIC / "design.yaml")
    for a, b in ((r.filter.rho, py_public.filter.rho), (r.filter.eta, py_public.filter.eta), (r.alpha, py_public.alpha),
                 (r.prediction["x"][1], py_public.prediction["x"][1])):
        assert abs(a - b) <= 1e-12 * abs(b)
    assert r.filter.omega_rad_s == py_public.filter.omega_rad_s


def test_infeasible_is_a_result_as_in_the_cli(designer_exe, tmp_path, public):
    plant, ctrl, err = public
    cfg = tmp_path / "d.yaml"
    cfg.write_text("alpha_min: 50.0\nalpha_max: 100.0\nglobal_seed: false\n")
    p, text = run_cli(designer_exe, tmp_path, config=cfg)
    assert p.returncode == 3, p.stderr
    r = scantwin.design(plant.freq_hz, plant.values, ctrl.values, err, axis="x",
                        alpha_min=50.0, alpha_max=100.0, global_seed=False)
    assert not r.feasible and r.status == json.loads(text)["status"] != "feasible"
    assert p.stderr.strip() == "designer: infeasible: " + r.reason
    assert without_times(r.json) == without_times(json.loads(text))


def cli_problem(stderr):
    """The problem of a CLI error line FILE:LINE: problem."""
    line = stderr.strip()
    m = re.match(r"^.*?:\d+: (.*)$", line)
    assert m, line
    return m.group(1)


def test_zero_diagonal_raises_the_cli_message(designer_exe, tmp_path, public):
    plant, ctrl, err = public
    P = plant.values.copy()
    P[3, 0, 0] = 0.0
    bad = tmp_path / "plant.csv"
    scantwin.write_plant_csv(bad, plant.freq_hz, P)
    p, _ = run_cli(designer_exe, tmp_path, plant=bad)
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        scantwin.design(plant.freq_hz, P, ctrl.values, err.arrays, fs=err.fs)
    assert str(e.value) == "P[3]: " + cli_problem(p.stderr)


def test_constant_axis_raises_the_cli_message(designer_exe, tmp_path, public):
    plant, ctrl, err = public
    arrays = [a.copy() for a in err.arrays]
    for a in arrays:
        a[:, 0] = 1.5
    bad = tmp_path / "errors.csv"
    scantwin.write_errors_csv(bad, arrays, fs=err.fs)
    p, _ = run_cli(designer_exe, tmp_path, errors=bad)
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        scantwin.design(plant.freq_hz, plant.values, ctrl.values, arrays, fs=err.fs)
    assert str(e.value) == "errors: " + cli_problem(p.stderr)


def option_errors(designer_exe, tmp_path, public, yaml_text, **options):
    """(the CLI's problem for a design.yaml of yaml_text, the ValueError of the same keyword options)."""
    plant, ctrl, err = public
    cfg = tmp_path / "d.yaml"
    cfg.write_text(yaml_text)
    p, _ = run_cli(designer_exe, tmp_path, config=cfg)
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        scantwin.design(plant.freq_hz, plant.values, ctrl.values, err, **options)
    return cli_problem(p.stderr), str(e.value)


def test_bad_option_raises_the_cli_message(designer_exe, tmp_path, public):
    plant, ctrl, err = public
    cli, py = option_errors(designer_exe, tmp_path, public, "gm_db: 100\n", gm_db=100)
    assert py == "options: " + cli
    with pytest.raises(ValueError) as e:
        scantwin.design(plant.freq_hz, plant.values, ctrl.values, err.arrays, fs=err.fs, no_such_key=1)
    assert "no_such_key" in str(e.value)


def test_bad_axis_raises_the_cli_message(designer_exe, tmp_path, public):
    plant, ctrl, err = public
    p, _ = run_cli(designer_exe, tmp_path, axis="q")
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        scantwin.design(plant.freq_hz, plant.values, ctrl.values, err.arrays, fs=err.fs, axis="q")
    # The CLI's --axis also takes a list x,y (cascades on several axes, issue 20) and says so; design()
    # takes one axis. Everything else of the message is the CLI's, word for word.
    py = str(e.value).split(": ", 1)[1]
    assert py.endswith(")")
    assert p.stderr.strip() == "designer: --axis: " + py[:-1] + ", or a list x,y)"


@pytest.mark.parametrize("change, words", [
    (lambda a: a.update(P=a["P"][:, :5]), "P: expected shape"),
    (lambda a: a.update(C=a["C"][:-1]), "C: expected shape"),
    (lambda a: a.update(freq_hz=a["freq_hz"][::-1].copy()), "strictly increasing"),
    (lambda a: a.update(fs=-1.0), "fs:"),
    (lambda a: a.update(errors=[a["errors"][0][:5]]), "at least 8"),
    (lambda a: a["errors"][0].__setitem__((7, 2), np.nan), "not a finite number"),
    (lambda a: a["P"].__setitem__((1, 2, 3), np.inf), "not a finite number"),
    (lambda a: a.update(disturbance=np.zeros((3, 6))), "disturbance: expected shape"),
    (lambda a: a.update(omega_rad_s=0.0), "omega_rad_s"),
])
def test_bad_arrays_raise_value_error(public, change, words):
    plant, ctrl, err = public
    a = dict(freq_hz=plant.freq_hz.copy(), P=plant.values.copy(), C=ctrl.values.copy(),
             errors=[x.copy() for x in err.arrays], fs=err.fs)
    change(a)
    with pytest.raises(ValueError, match=re.escape(words)):
        scantwin.design(**a)


def test_non_diagonal_controller_raises(public):
    plant, ctrl, err = public
    C = np.zeros((1000, 6, 6), complex)
    C[:, range(6), range(6)] = ctrl.values
    C[10, 0, 1] = 1e-3
    with pytest.raises(ValueError, match="diagonal"):
        scantwin.design(plant.freq_hz, plant.values, C, err.arrays, fs=err.fs)


def test_export_cbf_writes_the_cli_subproblems(designer_exe, tmp_path, public, py_public):
    plant, ctrl, err = public
    p, _ = run_cli(designer_exe, tmp_path, "--export-cbf", str(tmp_path / "cli"), config=PUBLIC / "design.yaml",
                   report="none")
    assert p.returncode == 0, p.stderr
    r = scantwin.design(plant.freq_hz, plant.values, ctrl.values, err, axis="x", config=PUBLIC / "design.yaml",
                        export_cbf=tmp_path / "py")
    cli = sorted(f.name for f in (tmp_path / "cli").iterdir())
    assert sorted(f.name for f in (tmp_path / "py").iterdir()) == cli
    assert len(cli) == r.json["iterations"]["socp_total"] > 0
    for name in cli:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_peak_band_without_points_raises_the_cli_message(designer_exe, tmp_path, public):
    cli, py = option_errors(designer_exe, tmp_path, public, "peak_band_hz: [600, 700]\n", peak_band_hz=[600, 700])
    # the CLI names the plant file where Python names the array
    assert py == "options: " + cli.replace(str(PUBLIC / "plant.csv"), "freq_hz")


def test_unwritable_mat_raises_value_error(public):
    plant, ctrl, err = public
    with pytest.raises(ValueError, match="mat: /nonexistent_dir_scantwin/d.mat"):
        scantwin.design(plant.freq_hz, plant.values, ctrl.values, err, config=PUBLIC / "design.yaml",
                        mat="/nonexistent_dir_scantwin/d.mat")
