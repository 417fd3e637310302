# scantwin.socp.solve against CVXOPT's conelp (an independent interior-point solver, Debian
# python3-cvxopt) on every CBF problem of tests/data/socp, and its calling convention.
import pathlib

import numpy as np
import pytest
import scipy.sparse as sp

import scantwin
from conftest import DATA

cvxopt = pytest.importorskip("cvxopt")
from cvxopt import solvers  # noqa: E402

CBF = sorted((DATA / "socp").glob("*.cbf")) + sorted((DATA / "socp" / "general").glob("*.cbf"))


def cvxopt_solve(p):
    solvers.options.update({"show_progress": False, "abstol": 1e-9, "reltol": 1e-9, "feastol": 1e-9,
                            "maxiters": 200})

    def m(M):
        M = M.tocoo()
        return cvxopt.spmatrix(M.data.tolist(), M.row.tolist(), M.col.tolist(), M.shape)

    args = dict(c=cvxopt.matrix(p["c"]), G=m(p["G"]), h=cvxopt.matrix(p["h"]), dims={"l": p["dims"]["l"],
                "q": p["dims"]["q"], "s": []})
    if p["b"].size:
        args.update(A=m(p["A"]), b=cvxopt.matrix(p["b"]))
    return solvers.conelp(**args)


STATUS = {"optimal": "solved", "primal infeasible": "primal_infeasible", "dual infeasible": "dual_infeasible"}
COMPARED = []


def outside_cvxopt_preconditions(p):
    """CVXOPT's conelp requires rank(A) = p and rank([G; A]) = n (its documentation); on problems
    without them (our dependent-row cases) its answer is not a reference."""
    A = p["A"].toarray()
    GA = np.vstack([p["G"].toarray(), A])
    return (A.shape[0] and np.linalg.matrix_rank(A) < A.shape[0]) or np.linalg.matrix_rank(GA) < GA.shape[1]


@pytest.mark.parametrize("path", CBF, ids=[p.name for p in CBF])
def test_agrees_with_cvxopt(path):
    p = scantwin.socp.read_cbf(path)
    r = scantwin.socp.solve(p["c"], p["G"], p["h"], p["dims"], p["A"] if p["b"].size else None,
                            p["b"] if p["b"].size else None)
    if outside_cvxopt_preconditions(p):
        pytest.skip("rank(A) < p or rank([G; A]) < n: outside CVXOPT's preconditions")
    try:
        ref = cvxopt_solve(p)
    except (ValueError, ArithmeticError) as e:
        pytest.skip("CVXOPT fails on this problem (%s)" % e)
    if ref["status"] not in STATUS:
        pytest.skip("CVXOPT gives no verdict (%s)" % ref["status"])  # nothing to compare against
    COMPARED.append(path.name)
    assert r["status"] == STATUS[ref["status"]], (r["status"], ref["status"])
    if r["status"] != "solved":
        return
    scale = max(1.0, abs(ref["primal objective"]))
    assert abs(r["primal_objective"] - ref["primal objective"]) <= 1e-6 * scale
    assert r["primal_residual"] <= 1e-8 and r["dual_residual"] <= 1e-8
    # Our x, z satisfy the KKT conditions to the solver's tolerance, checked here directly.
    G, h, c = p["G"], p["h"], p["c"]
    assert np.linalg.norm(G @ r["x"] + r["s"] - h) <= 1e-7 * max(1.0, np.linalg.norm(h))
    res = G.T @ r["z"] + c + (p["A"].T @ r["y"] if p["b"].size else 0)
    assert np.linalg.norm(res) <= 1e-7 * max(1.0, np.linalg.norm(c))


def test_most_cases_were_compared():
    # the comparison above is not vacuous: most of the CBF cases have a CVXOPT verdict
    assert len(COMPARED) >= len(CBF) - 5, COMPARED


def small():
    # minimize x0 + x1 s.t. ||(x0 - 1, x1 - 2)|| <= 1 (cone rows: t = 1, u = (x0 - 1, x1 - 2)); x0 + 2 x1 = 4
    c = np.array([1.0, 1.0])
    G = np.array([[0.0, 0.0], [-1.0, 0.0], [0.0, -1.0]])
    h = np.array([1.0, -1.0, -2.0])
    return c, G, h, {"l": 0, "q": [3]}, np.array([[1.0, 2.0]]), np.array([4.0])


def test_dense_and_sparse_give_the_same_answer():
    c, G, h, dims, A, b = small()
    rd = scantwin.socp.solve(c, G, h, dims, A, b)
    rs = scantwin.socp.solve(c, sp.csr_matrix(G), h, dims, sp.coo_matrix(A), b)
    assert rd["status"] == rs["status"] == "solved"
    np.testing.assert_allclose(rd["x"], rs["x"], rtol=1e-12, atol=1e-12)
    # closed form: on the line x0 = 4 - 2 x1 and the circle; minimize 4 - x1 -> the largest x1
    # with (3 - 2 x1)^2 + (x1 - 2)^2 <= 1: 5 x1^2 - 16 x1 + 12 <= 0 -> x1 = (16 + 4) / 10 = 2
    np.testing.assert_allclose(rd["x"], [0.0, 2.0], atol=1e-6)
    assert rd.iterations > 0 and rd.solve_time_s >= 0.0 and rd.x.shape == (2,)
    assert {"y", "z", "s", "primal_residual", "dual_residual", "gap"} <= set(rd)


def test_infeasible_is_a_status_as_in_cvxopt():
    # x >= 1 and x <= 0
    c, G, h = np.array([1.0]), np.array([[-1.0], [1.0]]), np.array([-1.0, 0.0])
    r = scantwin.socp.solve(c, G, h, {"l": 2, "q": []})
    ref = solvers.conelp(cvxopt.matrix(c), cvxopt.matrix(G), cvxopt.matrix(h), {"l": 2, "q": [], "s": []})
    assert r["status"] == "primal_infeasible" == STATUS[ref["status"]]
    # the certificate: G'z = 0, h'z = -1, z >= 0
    assert abs(G.T @ r["z"]).max() < 1e-8 and abs(h @ r["z"] + 1) < 1e-8 and r["z"].min() >= -1e-12


def test_settings_ecos_and_cvxopt_names():
    c, G, h, dims, A, b = small()
    r = scantwin.socp.solve(c, G, h, dims, A, b, max_iters=1)
    assert r["status"] == "max_iterations" and r["iterations"] == 1
    r = scantwin.socp.solve(c, G, h, dims, A, b, maxiters=1, show_progress=False)
    assert r["status"] == "max_iterations"


@pytest.mark.parametrize("args, words", [
    (lambda c, G, h, d, A, b: (c, G, h, {"l": 0, "q": [2]}, A, b), "cone rows"),
    (lambda c, G, h, d, A, b: (c, G[:, :1], h, d, A, b), "G has shape"),
    (lambda c, G, h, d, A, b: (c, G, h, d, A, None), "both A and b"),
    (lambda c, G, h, d, A, b: (np.array([np.nan, 1.0]), G, h, d, A, b), "c[0] is not finite"),
    (lambda c, G, h, d, A, b: (c, G, h, {"l": 0, "q": [3], "s": [2]}, A, b), "only the orthant"),
])
def test_bad_problem_raises_value_error(args, words):
    with pytest.raises(ValueError, match=words.replace("[", r"\[").replace("]", r"\]")):
        scantwin.socp.solve(*args(*small()))


def test_unknown_setting_raises():
    with pytest.raises(ValueError, match="unknown setting 'tolerance'"):
        scantwin.socp.solve(*small(), tolerance=1e-3)
    with pytest.raises(ValueError, match="feastol"):
        scantwin.socp.solve(*small(), feastol=-1.0)


def test_bad_cbf_raises_with_file_and_line(tmp_path):
    f = tmp_path / "bad.cbf"
    f.write_text("VER\n3\n\nOBJSENSE\nSIDEWAYS\n")
    with pytest.raises(ValueError, match=r"bad\.cbf:\d+: "):
        scantwin.socp.read_cbf(f)
