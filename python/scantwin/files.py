"""Readers and writers of ScanTwin's files (docs/data-formats.md), as numpy arrays.

The readers are the C++ strict readers the CLIs use: a bad file raises ValueError("FILE:LINE: problem").
Writers print every number with %.17g (a round trip is exact) and write atomically.
MAT files (run.mat of `twin run`, design.mat of `designer design --mat`) are MAT v7.3 (HDF5): load_mat
reads them with h5py (MATLAB: load('run.mat')).
"""
import json
import os
from collections import namedtuple

import numpy as np

from . import _scantwin

Frf = namedtuple("Frf", "freq_hz values metadata")  # values: P (N, 6, 6), C (N, 6) or |d| (N, 6)
Region = namedtuple("Region", "region sample_period_s t_s e")  # e: (n, 6) count


class ErrorRecord(namedtuple("ErrorRecord", "regions metadata")):
    """errors.csv: regions (list of Region(region id, sample period s, t_s (n,), e (n, 6) count))."""

    @property
    def arrays(self):
        return [r.e for r in self.regions]

    @property
    def fs(self):
        return 1.0 / self.regions[0].sample_period_s


def _meta(metadata):
    return [(str(k), str(v)) for k, v in (metadata or {}).items()]


def read_plant_csv(path):
    """plant.csv -> Frf(freq_hz (N,) Hz, P (N, 6, 6) complex count/N, metadata dict)."""
    return Frf(*_scantwin.read_plant_csv(os.fspath(path)))


def read_controller_csv(path):
    """controller.csv -> Frf(freq_hz, C (N, 6) complex N/count, metadata)."""
    return Frf(*_scantwin.read_controller_csv(os.fspath(path)))


def read_disturbance_csv(path):
    """disturbance.csv -> Frf(freq_hz, |d| (N, 6) count, metadata)."""
    return Frf(*_scantwin.read_disturbance_csv(os.fspath(path)))


def read_errors_csv(path):
    """errors.csv -> ErrorRecord(regions, metadata)."""
    regions, meta = _scantwin.read_errors_csv(os.fspath(path))
    return ErrorRecord([Region(*r) for r in regions], meta)


def read_filter_json(path):
    """filter.json -> dict."""
    with open(path) as f:
        return json.load(f)


def write_plant_csv(path, freq_hz, P, metadata=None):
    _scantwin.write_plant_csv(os.fspath(path), np.asarray(freq_hz, float), np.asarray(P, complex), _meta(metadata))


def write_controller_csv(path, freq_hz, C, metadata=None):
    _scantwin.write_controller_csv(os.fspath(path), np.asarray(freq_hz, float), np.asarray(C, complex),
                                   _meta(metadata))


def write_disturbance_csv(path, freq_hz, d, metadata=None):
    _scantwin.write_disturbance_csv(os.fspath(path), np.asarray(freq_hz, float), np.asarray(d, float),
                                    _meta(metadata))


def _errors_as_regions(errors, fs):
    """A list of (n, 6) arrays sampled at fs Hz, or an ErrorRecord -> list of Region (checked)."""
    if isinstance(errors, ErrorRecord):
        return list(errors.regions)
    if fs is None or not (np.isfinite(fs) and fs > 0):
        raise ValueError("fs: the sample rate of errors must be a finite rate > 0 Hz (got %r)" % (fs,))
    if isinstance(errors, np.ndarray) and errors.ndim == 2:
        errors = [errors]
    regions = []
    for i, e in enumerate(errors):
        e = np.asarray(e, dtype=float)
        if e.ndim != 2 or e.shape[1] != 6:
            raise ValueError("errors[%d]: expected shape (n, 6), columns x y tz z tx ty (got %s)" % (i, e.shape))
        if e.shape[0] < 8:
            raise ValueError("errors[%d]: %d samples, a region needs at least 8" % (i, e.shape[0]))
        if not np.all(np.isfinite(e)):
            raise ValueError("errors[%d][%d]: not a finite number" % (i, np.argwhere(~np.isfinite(e))[0][0]))
        regions.append(Region(i + 1, 1.0 / fs, np.arange(e.shape[0]) / fs, np.ascontiguousarray(e)))
    if not regions:
        raise ValueError("errors: no region")
    return regions


def _regions_arg(regions):
    return [(int(r.region), float(r.sample_period_s), np.asarray(r.t_s, float), np.asarray(r.e, float))
            for r in regions]


def write_errors_csv(path, errors, fs=None, metadata=None):
    """errors: an ErrorRecord or a list of per-region (n, 6) arrays sampled at fs Hz."""
    _scantwin.write_errors_csv(os.fspath(path), _regions_arg(_errors_as_regions(errors, fs)), _meta(metadata))


def write_run_mat(report_dir, out_path, title="run"):
    """Builds run.mat from a run's report folder (what `twin run` does at its end); returns the message."""
    return _scantwin.write_run_mat(os.fspath(report_dir), os.fspath(out_path), title)


def _h5_value(f, obj):
    import h5py
    if isinstance(obj, h5py.Group):
        return {k: _h5_value(f, obj[k]) for k in obj.keys()}
    cls = obj.attrs.get("MATLAB_class", b"")
    cls = cls.decode() if isinstance(cls, bytes) else str(cls)
    if obj.attrs.get("MATLAB_empty", 0):
        return np.zeros((0, 0))
    data = obj[()]
    if cls == "cell":
        return [_h5_value(f, f[ref]) for ref in np.asarray(data).T.ravel()]
    if cls == "char":
        return "".join(chr(c) for c in np.asarray(data).T.ravel())
    if data.dtype.names and "real" in data.dtype.names:
        data = data["real"] + 1j * data["imag"]
    if cls == "logical":
        data = data.astype(bool)
    # HDF5 holds MATLAB's column-major array with its dims reversed: transpose back to MATLAB's dims.
    data = np.asarray(data).T
    return data


def load_mat(path):
    """Reads a ScanTwin MAT v7.3 file (run.mat, design.mat) with h5py into a dict of numpy arrays,
    strings, lists (cells) and dicts (structs), with MATLAB's dims: P is (6, 6, N) as in MATLAB
    (P[:, :, k] the matrix at freq_hz[k]); an n x 1 vector is (n, 1)."""
    import h5py  # Debian python3-h5py
    with h5py.File(os.fspath(path), "r") as f:
        return {k: _h5_value(f, f[k]) for k in f.keys() if not k.startswith("#")}
