"""ScanTwin from Python: the data-based peak-filter design, our SOCP solver, the data files.

    import scantwin
    r = scantwin.design(freq_hz, P, C, errors, fs=2000.0, axis="x")
    r.feasible, r.filter, r.alpha, r.prediction["x"], r.binding, r.margins
    print(r.brief_report); open("filter.json", "w").write(r.to_json())

Units (docs/data-formats.md): frequencies in Hz (omega in rad/s), P in count per N (or N m),
C in N (or N m) per count, errors in count (x y z: 1 count = 1 nm; tz tx ty: 1 count = 1 nrad).
Axis order of every 6-vector and 6 x 6 matrix: scantwin.AXES = ("x", "y", "tz", "z", "tx", "ty").

A caller's mistake (a bad array, option or file) raises ValueError with one line, the message the
`designer` CLI prints for the same problem (the array's name where the CLI names file and line).
A numerical outcome (no feasible filter, a solver status) is a result, never an exception.

Submodules: scantwin.socp (solve, read_cbf), scantwin.files (readers/writers, load_mat).
"""
import json
import math
import os
import tempfile
from collections import namedtuple

import numpy as np

from . import _scantwin
from . import socp  # noqa: F401  (scantwin.socp.solve)
from .files import (  # noqa: F401
    ErrorRecord, Frf, Region, load_mat, read_controller_csv, read_disturbance_csv, read_errors_csv,
    read_filter_json, read_plant_csv, write_controller_csv, write_disturbance_csv, write_errors_csv,
    write_plant_csv, write_run_mat)
from .files import _regions_arg, _errors_as_regions

__all__ = ["AXES", "design", "DesignResult", "PeakFilter", "simulate", "socp", "version"]

AXES = ("x", "y", "tz", "z", "tx", "ty")
__version__ = _scantwin.version()


def version():
    """The designer's version string (as `designer --version`)."""
    return _scantwin.version()


class PeakFilter(namedtuple("PeakFilter", "omega_rad_s rho eta")):
    """The peak filter of eq. 1: F(s) = (s^2 + 2 rho omega s + omega^2) / (s^2 + 2 eta omega s + omega^2)."""

    @property
    def f_hz(self):
        return self.omega_rad_s / (2.0 * math.pi)

    def frequency_response(self, freq_hz):
        """F(j w) at the given frequencies (Hz), continuous-time eq. 1."""
        w = 2.0 * np.pi * np.asarray(freq_hz, dtype=float)
        o = self.omega_rad_s
        return (o * o - w * w + 2j * self.rho * o * w) / (o * o - w * w + 2j * self.eta * o * w)


class DesignResult:
    """The outcome of scantwin.design (the same content as the CLI's filter.json).

    feasible, status, reason, warnings; filter (PeakFilter) and filters (list, one per designed
    axis); alpha (1/count, eq. 18); binding (the active constraints: constraint, f_hz, value);
    prediction {axis: (rms_without, rms_with)} in count (eq. 29); margins and margins_without_filter
    (gain_margin_db, phase_margin_deg, ...); brief_report and full_report (the CLI's text);
    json (the dict) and to_json() (the text of filter.json, byte for byte as `designer design`).
    """

    def __init__(self, raw):
        self._text = raw["json"]
        self.json = json.loads(self._text)
        j = self.json
        self.feasible = bool(raw["feasible"])
        self.status = raw["status"]
        self.reason = raw["reason"]
        self.warnings = list(raw["warnings"])
        self.brief_report = raw["brief"]
        self.full_report = raw["full"]
        self.axis = j["axis"]
        self.filter = PeakFilter(j["omega_rad_s"], j["rho"], j["eta"])
        self.filters = [self.filter]
        self.alpha = j["alpha"]
        self.binding = list(j.get("active_constraints", []))
        self.prediction = {a: (v["without"], v["with"]) for a, v in j.get("predicted_rms", {}).items()}
        self.margins = j.get("margins", {})
        self.margins_without_filter = j.get("margins_without_filter", {})

    def to_json(self):
        """filter.json's text (indent 2, trailing newline), identical to the CLI's for the same input."""
        return self._text

    def __repr__(self):
        return "DesignResult(%s)" % self.brief_report.strip()


def _complex(name, a):
    a = np.asarray(a)
    if not np.issubdtype(a.dtype, np.number):
        raise ValueError("%s: expected a numeric array (got dtype %s)" % (name, a.dtype))
    a = a.astype(complex)
    if not np.all(np.isfinite(a)):
        k = np.argwhere(~np.isfinite(a))[0]
        raise ValueError("%s%s: not a finite number" % (name, list(k)))
    return a


def _freq(freq_hz):
    f = np.asarray(freq_hz, dtype=float)
    if f.ndim != 1 or f.size < 2:
        raise ValueError("freq_hz: expected a 1-D array of at least 2 frequencies (Hz)")
    if not np.all(np.isfinite(f)) or not np.all(f > 0):
        raise ValueError("freq_hz[%d]: must be a finite frequency > 0 Hz" % np.argmax(~(np.isfinite(f) & (f > 0))))
    d = np.diff(f)
    if not np.all(d > 0):
        k = int(np.argmax(~(d > 0))) + 1
        raise ValueError("freq_hz[%d]: %g Hz is not above the previous point (strictly increasing)" % (k, f[k]))
    return f


def _plant(P, n):
    """P as (N, 6, 6) outputs x inputs; also python-control's (outputs, inputs, N) = (6, 6, N)."""
    P = _complex("P", P)
    if P.shape == (n, 6, 6):
        return np.ascontiguousarray(P)
    if P.shape == (6, 6, n):  # python-control FrequencyResponseData.fresp order
        return np.ascontiguousarray(np.moveaxis(P, 2, 0))
    raise ValueError("P: expected shape (N, 6, 6) or (6, 6, N) with N = %d frequency points (got %s)" % (n, P.shape))


def _controller(C, n):
    """C as (N, 6) diagonal entries; (N, 6, 6) or (6, 6, N) diagonal matrices; (6, N)."""
    C = _complex("C", C)
    if C.ndim == 3:
        if C.shape == (6, 6, n):
            C = np.moveaxis(C, 2, 0)
        if C.shape != (n, 6, 6):
            raise ValueError("C: expected shape (N, 6), (N, 6, 6) or (6, 6, N) with N = %d (got %s)" % (n, C.shape))
        off = C.copy()
        off[:, range(6), range(6)] = 0
        if np.any(off != 0):
            k, o, i = np.argwhere(off != 0)[0]
            raise ValueError("C[%d, %d, %d]: the controller must be diagonal (C_%s_%s is not zero)"
                             % (k, o, i, AXES[o], AXES[i]))
        C = C[:, range(6), range(6)]
    elif C.shape == (6, n) and n != 6:
        C = C.T
    if C.shape != (n, 6):
        raise ValueError("C: expected shape (N, 6) with N = %d frequency points (got %s)" % (n, C.shape))
    return np.ascontiguousarray(C)


def _hz(v):
    return "%g" % v


def _check_design_data(f, P, regions, disturbance, ax):
    """The design's requirements on the data, with the CLI's messages (designer/app check_design_data):
    only the location differs (the array and index instead of FILE:LINE)."""
    for k in range(len(f)):
        for m in range(6):
            if not abs(P[k, m, m]) > 0.0:
                raise ValueError("P[%d]: P_%s_%s is zero at %s Hz (the interaction matrix, eq. 16, divides by it)"
                                 % (k, AXES[m], AXES[m], _hz(f[k])))
    if disturbance is not None:
        if not np.any(disturbance[:, ax] > 0.0):
            raise ValueError("disturbance: column '%s' (the designed axis) is zero at every frequency point" % AXES[ax])
    elif not any(np.any(e[:, ax] != e[0, ax]) for (_, _, _, e) in regions):
        raise ValueError("errors: column '%s' (the designed axis) is constant in every region: its disturbance "
                         "spectrum is zero" % AXES[ax])


def design(freq_hz, P, C, errors, fs=None, axis="x", disturbance=None, omega_rad_s=None, config=None,
           mat=None, export_cbf=None, **options):
    """Designs the peak filter of one axis (paper section 3: eq. 10, bisection on alpha, CCP, eq. 29).

    freq_hz      (N,) Hz, strictly increasing, > 0: the FRF points.
    P            (N, 6, 6) complex, P[k, out, in] in count per N (N m); python-control's
                 FrequencyResponseData order (outputs, inputs, N) = (6, 6, N) is accepted too.
    C            (N, 6) complex diagonal controller in N (N m) per count; (N, 6, 6) or (6, 6, N)
                 diagonal matrices are accepted (off-diagonal entries must be zero).
    errors       list of per-region (n, 6) arrays of the scan error without the filter, count,
                 columns in AXES order, sampled at fs Hz (region ids 1..R in list order); or a
                 scantwin.ErrorRecord (read_errors_csv), then fs is taken from it.
    fs           sample rate of errors, Hz.
    axis         the designed axis, one of AXES.
    disturbance  (N, 6) |d| on the FRF points, count (default: estimated from errors, eq. 10).
    omega_rad_s  the peak frequency (default: the largest region-averaged error amplitude).
    config       a design.yaml file (as `designer design --config`); **options override its keys:
                 gm_db, pm_deg, beta, rho_ini, eta_ini, alpha_min, alpha_max, alpha_stop_ratio,
                 gershgorin_band, peak_band_hz, ccp_tol, ccp_max_iterations, constraint_margin,
                 global_seed (docs/data-formats.md "Design settings").
    mat          also write the design's inputs and result as a MAT v7.3 file here (design.mat).
    export_cbf   write every SOCP subproblem as CBF into this directory (created), named
                 stepSSS_ccpIII.cbf, as `designer design --export-cbf` (scantwin.socp.read_cbf reads them).

    Returns a DesignResult; an infeasible design is a result (r.feasible False, r.reason).
    Raises ValueError (one line) for bad input.
    """
    ax = AXES.index(axis) if axis in AXES else None
    if ax is None:
        raise ValueError("axis: unknown axis '%s' (expected one of x y tz z tx ty)" % axis)
    f = _freq(freq_hz)
    Pn = _plant(P, f.size)
    Cn = _controller(C, f.size)
    regions = _errors_as_regions(errors, fs)
    d = None
    if disturbance is not None:
        d = np.asarray(disturbance, dtype=float)
        if d.shape != (f.size, 6):
            raise ValueError("disturbance: expected shape (N, 6) with N = %d (got %s)" % (f.size, d.shape))
        if not np.all(np.isfinite(d)) or np.any(d < 0):
            raise ValueError("disturbance: every |d| must be finite and >= 0 count")
    if omega_rad_s is not None and not (math.isfinite(omega_rad_s) and omega_rad_s > 0):
        raise ValueError("omega_rad_s: must be a finite frequency > 0 rad/s (got %r)" % (omega_rad_s,))
    _check_design_data(f, Pn, regions, d, ax)
    if export_cbf is not None:
        os.makedirs(export_cbf, exist_ok=True)
    _check_peak_band(f, options.get("peak_band_hz") if "peak_band_hz" in options else
                     (_load_yaml_keys(config).get("peak_band_hz") if config is not None else None),
                     "options" if "peak_band_hz" in options else str(config), omega_rad_s)
    opts_path, label, tmp = "", "", None
    try:
        if options:
            # The keys of the file first, then the keyword options (a JSON object is valid design.yaml).
            merged = _load_yaml_keys(config) if config is not None else {}
            merged.update(options)
            tmp = tempfile.NamedTemporaryFile("w", suffix=".json", delete=False)
            json.dump(merged, tmp)
            tmp.close()
            opts_path, label = tmp.name, "options"
        elif config is not None:
            opts_path = os.fspath(config)
        raw = _scantwin.design(f, Pn, Cn, _regions_arg(regions), axis, d, omega_rad_s, opts_path, label,
                               os.fspath(mat) if mat is not None else "",
                               os.fspath(export_cbf) if export_cbf is not None else "")
    finally:
        if tmp is not None:
            os.unlink(tmp.name)
    return DesignResult(raw)


def _check_peak_band(f, band, where, omega_rad_s):
    """The CLI's check of peak_band_hz against the FRF grid (only when omega is not given)."""
    if omega_rad_s is not None or not isinstance(band, (list, tuple)) or len(band) != 2:
        return  # a malformed band is the options loader's to report
    lo, hi = float(band[0]), float(band[1])
    if not np.any((f >= lo) & (f <= hi)):
        raise ValueError("%s: key 'peak_band_hz': [%s, %s] Hz holds no FRF point of freq_hz (%s .. %s Hz)"
                         % (where, _hz(lo), _hz(hi), _hz(f[0]), _hz(f[-1])))


def _load_yaml_keys(path):
    import yaml  # Debian python3-yaml; only for config= together with keyword options
    with open(path) as fh:
        data = yaml.safe_load(fh) or {}
    if not isinstance(data, dict):
        raise ValueError("%s:1: expected a mapping of design settings" % path)
    return data


Simulation = namedtuple("Simulation", "name freq_hz P P_model C errors fs rms_count seed")


def simulate(scenario_path):
    """Runs a scenario offline, as `stage_sim export` does: the closed-loop identification of the
    plant (6 multisine experiments) and one scan without peak filter.

    Returns Simulation(name, freq_hz (N,), P (N, 6, 6) measured, P_model (N, 6, 6) analytic,
    C (N, 6), errors (ErrorRecord: the scan's error per region, count), fs (record rate, Hz),
    rms_count (6,), seed). A bad scenario file raises ValueError("FILE:LINE: key '...': problem").
    """
    r = _scantwin.simulate(os.fspath(scenario_path))
    f, P = r["plant"]
    _, Pm = r["plant_model"]
    _, C = r["controller"]
    errors = ErrorRecord([Region(*t) for t in r["errors"]], {})
    return Simulation(r["name"], f, P, Pm, C, errors, r["record_rate_hz"], r["rms_count"], r["seed"])
