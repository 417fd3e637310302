"""Our interior-point SOCP solver (designer/socp), with ECOS's and CVXOPT's calling convention.

    minimize c'x  subject to  G x + s = h, s in K,  A x = b
    K = R_+^l x Q^{q[0]} x ... ,  Q^q = {(t, u): t >= ||u||_2}  (first entry the bound, as ECOS/CVXOPT)

    r = scantwin.socp.solve(c, G, h, {"l": l, "q": [q0, q1, ...]}, A, b, feastol=1e-8)
    r["x"], r["y"], r["z"], r["s"], r["status"], r["iterations"], r["primal_residual"], r["solve_time_s"]

G and A: scipy.sparse matrices (any format) or dense arrays (cvxopt matrices via numpy.array(G)).
Duals follow ECOS and CVXOPT: A'y + G'z + c = 0, z in K.
status: "solved", "primal_infeasible" (y, z a certificate), "dual_infeasible" (x, s a certificate),
"max_iterations", "inaccurate", "numerical_error" -- a result, never an exception.
Settings (keywords): feastol, abstol, reltol (1e-8), feastol_inacc, abstol_inacc, reltol_inacc,
max_iterations (100; ECOS's max_iters and CVXOPT's maxiters are accepted), refinement_steps,
equilibrate, static_regularization, verbose (CVXOPT's show_progress accepted).
"""
import os

import numpy as np

from . import _scantwin

_ALIASES = {"max_iters": "max_iterations", "maxiters": "max_iterations", "show_progress": "verbose"}


def _csc(M, rows, cols, name):
    """(indptr, indices, data) of M in CSC form, without requiring scipy for dense input."""
    if M is None:
        return (np.zeros(cols + 1, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0))
    if hasattr(M, "tocsc"):  # scipy.sparse
        if M.shape != (rows, cols):
            raise ValueError("socp.solve: %s has shape %s, expected %s" % (name, M.shape, (rows, cols)))
        m = M.tocsc()
        m.sum_duplicates()
        return (m.indptr.astype(np.int64), m.indices.astype(np.int64), m.data.astype(float))
    d = np.asarray(M, dtype=float)
    if d.ndim == 1 and rows == 1:
        d = d.reshape(1, -1)
    if d.shape != (rows, cols):
        raise ValueError("socp.solve: %s has shape %s, expected %s" % (name, d.shape, (rows, cols)))
    indptr, indices, data = [0], [], []
    for j in range(cols):
        nz = np.nonzero(d[:, j])[0]
        indices.extend(nz)
        data.extend(d[nz, j])
        indptr.append(len(indices))
    return (np.asarray(indptr, np.int64), np.asarray(indices, np.int64), np.asarray(data, float))


def _vec(v, name):
    a = np.asarray(v, dtype=float).ravel()
    if not np.all(np.isfinite(a)):
        raise ValueError("socp.solve: %s[%d] is not finite" % (name, np.argmax(~np.isfinite(a))))
    return a


class SolveResult(dict):
    """dict of the result (keys x y z s status iterations primal_objective dual_objective
    primal_residual dual_residual gap relative_gap solve_time_s linear_solves refinement_steps),
    also as attributes (r.x, r.status)."""

    def __getattr__(self, k):
        try:
            return self[k]
        except KeyError:
            raise AttributeError(k)


def solve(c, G, h, dims, A=None, b=None, **settings):
    """Solves the SOCP (see the module's doc). Bad data (shapes, non-finite, dims) raises ValueError."""
    c = _vec(c, "c")
    h = _vec(h, "h")
    if not isinstance(dims, dict) or set(dims) - {"l", "q", "s", "e", "ep"}:
        raise ValueError("socp.solve: dims must be a dict {'l': int, 'q': [int, ...]}")
    if dims.get("s") or dims.get("e") or dims.get("ep"):
        raise ValueError("socp.solve: only the orthant 'l' and second-order cones 'q' are supported")
    l = int(dims.get("l", 0))
    q = [int(x) for x in dims.get("q", [])]
    if l < 0 or any(x < 1 for x in q) or l + sum(q) != h.size:
        raise ValueError("socp.solve: dims l = %d and q = %s give %d cone rows, h has %d" % (l, q, l + sum(q), h.size))
    if (A is None) != (b is None):
        raise ValueError("socp.solve: give both A and b, or neither")
    b = np.zeros(0) if b is None else _vec(b, "b")
    st = {}
    for k, v in settings.items():
        st[_ALIASES.get(k, k)] = v
    r = _scantwin.solve(c, _csc(G, h.size, c.size, "G"), h, l, q, _csc(A, b.size, c.size, "A"), b, st)
    return SolveResult(r)


def read_cbf(path):
    """A CBF v3 file (our --export-cbf, Mosek's format) -> dict(c, G, h, dims, A, b, maximize,
    objective_constant), in minimization form (OBJSENSE MAX: c negated), ready for
    solve(p["c"], p["G"], p["h"], p["dims"], p["A"], p["b"]). G and A are scipy.sparse.csc_matrix.
    A bad file raises ValueError("FILE:LINE: problem")."""
    import scipy.sparse as sp
    r = _scantwin.read_cbf(os.fspath(path))

    def mat(t):
        rows, cols, indptr, indices, data = t
        return sp.csc_matrix((data, indices, indptr), shape=(rows, cols))

    return {"c": r["c"], "G": mat(r["G"]), "h": r["h"], "dims": {"l": r["l"], "q": list(r["q"])},
            "A": mat(r["A"]), "b": r["b"], "maximize": r["maximize"], "objective_constant": r["objective_constant"]}
