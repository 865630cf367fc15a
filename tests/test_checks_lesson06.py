"""Exercise check of lesson 06 (issue 26): full marks for every valid form, each catalogued mistake fails with its
own diagnosis, and every expected value (visible and hidden) agrees with an independent computation."""

import contextlib
import itertools

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks, metrics
from gradelib.checks import framework, lesson06
from gradelib.closure import cone_edges

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


# ---------------------------------------------------------------- answers written as students write them
def worked(forces, points, mu, torque_scale, num_edges=8, normalise=True, unit_magnitude=False, scale=lambda tau, rho: tau / rho,
           clamp=True, guard=True, sign=1.0):
    """The lesson's worked answer (cone_edges, the torque by hand, ConvexHull), with one knob per mistake."""
    forces = np.asarray(forces, dtype=float)
    d = forces.shape[1]
    W = []
    for f, p in zip(forces, np.asarray(points, dtype=float)):
        for e in cone_edges(f / np.linalg.norm(f) if normalise else f, mu, num_edges=num_edges):
            e = e / np.linalg.norm(e) if unit_magnitude else e
            tau = np.atleast_1d(np.cross(p, e)) if d == 3 else np.array([p[0] * e[1] - p[1] * e[0]])
            W.append(np.concatenate([e, sign * scale(tau, torque_scale)]))
    W = np.array(W)
    if guard and np.linalg.matrix_rank(W - W.mean(axis=0)) < W.shape[1]:
        return 0.0
    try:
        offsets = -ConvexHull(W).equations[:, -1]
    except QhullError:
        if not guard:
            raise
        return 0.0
    return float(max(0.0, offsets.min())) if clamp else float(offsets.min())


def listy(forces, points, mu, torque_scale):
    """Lists of arrays only (the homework's types): indexes forces[i], no .shape."""
    W = []
    for i in range(len(forces)):
        n = forces[i] / np.linalg.norm(forces[i])
        for e in cone_edges(n, mu, 8):
            tau = np.cross(points[i], e) if len(n) == 3 else points[i][0] * e[1] - points[i][1] * e[0]
            W.append(np.hstack([e, np.asarray(tau) / torque_scale]))
    try:
        hull = ConvexHull(np.array(W))
    except QhullError:
        return 0
    return max(0.0, float(np.min(-hull.equations[:, -1])))


def listy_hull(W):
    try:
        return max(0.0, float(np.min(-ConvexHull(W).equations[:, -1])))
    except QhullError:
        return 0.0


def minkowski_linf(forces, points, mu, torque_scale):
    """L-infinity written out: every choice of one edge (or nothing) per contact, summed."""
    forces, points = np.asarray(forces, float), np.asarray(points, float)
    per = []
    for f, p in zip(forces, points):
        es = cone_edges(f / np.linalg.norm(f), mu, 8)
        ws = [np.zeros(3 if len(f) == 2 else 6)]
        for e in es:
            tau = np.cross(p, e) if len(f) == 3 else p[0] * e[1] - p[1] * e[0]
            ws.append(np.hstack([e, np.asarray(tau) / torque_scale]))
        per.append(ws)
    S = np.array([np.sum(c, axis=0) for c in itertools.product(*per)])
    try:
        return max(0.0, float(np.min(-ConvexHull(S).equations[:, -1])))
    except QhullError:
        return 0.0


STUDENT_MISTAKES = {
    "Linf": minkowski_linf,
    "no torque scale": lambda f, p, mu, rho: worked(f, p, mu, rho, scale=lambda tau, r: tau),
    "torque times scale": lambda f, p, mu, rho: worked(f, p, mu, rho, scale=lambda tau, r: tau * r),
    "unit-magnitude edges": lambda f, p, mu, rho: worked(f, p, mu, rho, unit_magnitude=True),
    "forces not normalised": lambda f, p, mu, rho: worked(f, p, mu, rho, normalise=False),
    "4 edges": lambda f, p, mu, rho: worked(f, p, mu, rho, num_edges=4),
    "negative outside closure": lambda f, p, mu, rho: worked(f, p, mu, rho, clamp=False),
    "flat hull": lambda f, p, mu, rho: worked(f, p, mu, rho, guard=False),
}


def test_the_catalogue_is_complete():
    assert sorted(STUDENT_MISTAKES) == sorted(m.name for m in lesson06.MISTAKES)
    assert len({m.message for m in lesson06.MISTAKES}) == len(lesson06.MISTAKES)


@pytest.mark.parametrize("answer", [
    lambda f, p, mu, rho: metrics.ferrari_canny(f, p, mu, "L1", 8, rho),         # the reference (allowed in tests)
    worked,                                                                      # the lesson's worked answer
    listy,                                                                       # lists of arrays only
    lambda f, p, mu, rho: worked(f, p, mu, rho, sign=-1.0),                       # f x p: the torques' sign is an isometry
    lambda f, p, mu, rho: worked(-np.asarray(f, float), p, mu, rho),             # outward normals: w -> -w, the same distance
    lambda f, p, mu, rho: np.array(worked(f, p, mu, rho)),                      # a 0-d array
    lambda f, p, mu, rho: np.array([worked(f, p, mu, rho)]),                    # a one-element array
], ids=["reference", "worked", "lists", "f-cross-p", "outward", "0-d-array", "1-element"])
def test_valid_forms_score_full_marks(answer):
    result = checks.check_ferrari_canny(answer)
    assert result.score == result.total == 10 and not result.diagnosis, repr(result)


@contextlib.contextmanager
def visible_only():
    """The hidden cases set aside (the L-infinity answers' Minkowski sum of four spatial contacts takes qhull a minute)."""
    saved = {title: list(factories) for title, factories in framework._HIDDEN.items()}
    framework.clear_hidden()
    try:
        yield
    finally:
        framework._HIDDEN.update(saved)


@pytest.mark.parametrize("mistake", lesson06.MISTAKES, ids=lambda m: m.name)
def test_each_mistake_fails_with_its_own_diagnosis(mistake):
    fast_linf = lambda f, p, mu, rho: metrics.ferrari_canny(f, p, mu, "Linf", 8, rho)  # noqa: E731  (the same values, by facets)
    for impl in (fast_linf if mistake is lesson06.LINF else mistake.impl, STUDENT_MISTAKES[mistake.name]):
        with visible_only() if impl is minkowski_linf else contextlib.nullcontext():
            result = checks.check_ferrari_canny(impl)
        assert result.score < result.total and result.diagnosis == mistake.message, (mistake.name, repr(result))
        text = repr(result)
        assert text.count(mistake.message) == 1 and "(see the diagnosis above)" in text
        # and it fails a hidden case too (the flat hull is visible's business: no hidden grasp is flat)
        hidden_failed = [label for label, status, _ in result.rows if label.startswith("hidden") and status != "passed"]
        assert bool(hidden_failed) == (mistake.name != "flat hull") or impl is minkowski_linf, mistake.name


def test_the_linf_mistake_is_the_linf_epsilon():
    """The catalogue's L-infinity answer (qhull on the Minkowski sum) equals metrics' facet method on every visible case."""
    for case in lesson06._ferrari_cases():
        assert lesson06.LINF.impl(*case.args) == pytest.approx(metrics.ferrari_canny(*case.args[:3], "Linf", 8, case.args[3]), abs=1e-9)


def test_zero_for_every_spatial_grasp_fails():
    """The issue's forger: right in the plane, 0 in 3-D. The ring, the skew grasp and three hidden grasps are in closure."""
    def forger(f, p, mu, rho):
        return worked(f, p, mu, rho) if np.shape(f)[1] == 2 else 0.0

    result = checks.check_ferrari_canny(forger)
    failed = {label for label, status, _ in result.rows if status != "passed"}
    assert {"3-D ring of three fingers, mu = 0.5", "3-D grasp, forces of unequal lengths", "hidden case 1", "hidden case 2"} <= failed
    assert result.score == result.total - 4


def test_an_unknown_mistake_gets_the_case_hints():
    result = checks.check_ferrari_canny(lambda f, p, mu, rho: 2 * worked(f, p, mu, rho))
    assert result.diagnosis == "" and failed_with(result, "planar antipodal pair, mu = 1", "nearest facet")


@pytest.mark.guarded
def test_the_reference_is_refused():
    def on_edge_wrenches(f, p, mu, rho):
        W = metrics.edge_wrenches(f, p, mu, 8, rho)
        return listy_hull(W.reshape(-1, W.shape[-1]))

    for answer in (lambda f, p, mu, rho: metrics.ferrari_canny(f, p, mu, "L1", 8, rho), on_edge_wrenches):
        result = checks.check_ferrari_canny(answer)
        assert result.score == 0 and all("write it yourself" in message for _, _, message in result.rows), repr(result)
    assert checks.check_ferrari_canny(worked).score == 10  # the worked answer uses only cone_edges and numpy


# ---------------------------------------------------------------- the expected values, computed independently
def _wrenches(forces, points, mu, rho):
    forces, points = np.asarray(forces, float), np.asarray(points, float)
    out = []
    for f, p in zip(forces, points):
        for e in cone_edges(f / np.linalg.norm(f), mu, 8):
            tau = np.cross(p, e) if len(f) == 3 else [p[0] * e[1] - p[1] * e[0]]
            out.append(np.hstack([e, np.asarray(tau) / rho]))
    return np.array(out)


def brute_force_epsilon(W, chunk=20_000):
    """max(0, distance to the nearest facet) by enumerating every hyperplane through n of the points that has all
    points on one side (no qhull): the facets of conv(W). Returns (epsilon, unit normal of the nearest facet)."""
    K, n = W.shape
    if np.linalg.matrix_rank(W - W.mean(axis=0)) < n:
        return 0.0, None
    best, best_u = np.inf, None
    combos = itertools.combinations(range(K), n)
    while True:
        block = np.array(list(itertools.islice(combos, chunk)))
        if not len(block):
            break
        A = W[block]                                          # (c, n, n)
        D = A[:, 1:] - A[:, :1]                               # (c, n - 1, n)
        _, s, vt = np.linalg.svd(D)
        ok = s[:, -1] > 1e-9 * max(1.0, s[:, 0].max())        # n - 1 independent directions
        u = vt[:, -1][ok]                                     # (c', n) normal of the hyperplane
        b = np.einsum("cn,cn->c", u, A[ok, 0])
        side = W @ u.T - b                                    # (K, c')
        below, above = np.all(side <= 1e-9, axis=0), np.all(side >= -1e-9, axis=0)
        u = np.where(above[:, None], -u, u)                   # outward normal: every point on the side u . w <= b
        b = np.where(above, -b, b)
        facet = below | above
        if np.any(facet):
            i = np.argmin(b[facet])
            if b[facet][i] < best:
                best, best_u = float(b[facet][i]), u[facet][i]
    return max(0.0, best), best_u


def radial(W, u):
    """max t with t u in conv(W), by linear programming (lambda >= 0, sum lambda = 1, W' lambda = t u)."""
    K, n = W.shape
    A = np.hstack([W.T, -u[:, None]])
    A = np.vstack([A, np.r_[np.ones(K), 0.0]])
    res = linprog(np.r_[np.zeros(K), -1.0], A_eq=A, b_eq=np.r_[np.zeros(n), 1.0], bounds=[(0, None)] * K + [(None, None)],
                  method="highs")
    assert res.status == 0
    return -res.fun


def _all_cases():
    import instructor.hidden.lesson06 as hidden

    return [(c, c.expected) for c in lesson06._ferrari_cases()] + [(c, c.reference()) for c in hidden.ferrari_hidden()]


@pytest.mark.parametrize("index", range(10))
def test_expected_values_agree_with_an_independent_computation(index):
    case, expected = _all_cases()[index]
    forces, points, mu, rho = case.args
    W = _wrenches(forces, points, mu, rho)
    if len(W) <= 24:
        eps, u = brute_force_epsilon(W)
    else:  # four spatial contacts: C(32, 6) hyperplanes are too many here; qhull on our own edges, then the LP checks below
        hull = ConvexHull(W)
        i = np.argmin(-hull.equations[:, -1])
        eps, u = max(0.0, float(-hull.equations[i, -1])), hull.equations[i, :-1]
    assert expected == pytest.approx(eps, abs=1e-9), case.id
    if eps > 0:  # the facet's plane supports the hull at distance epsilon, the ray along its normal leaves there, no ray earlier
        assert np.max(W @ u) == pytest.approx(eps, abs=1e-9)
        assert radial(W, u) == pytest.approx(eps, abs=1e-7)
        for v in np.random.default_rng(index).normal(size=(30, W.shape[1])):
            assert radial(W, v / np.linalg.norm(v)) >= eps - 1e-7
    if case.id in ("fc/ring", "fc/skew") or case.id.startswith("fc/spatial-") and case.id != "fc/spatial-outside":
        assert eps > 0.05, case.id  # 3-D grasps in closure with a clear margin


def test_closed_forms():
    cases = {c.id: c for c in lesson06._ferrari_cases()}
    for cid, (mu, r, rho) in {"fc/closed-form": (1.0, 0.05, 0.05), "fc/torque-scale": (1.0, 0.05, 0.1)}.items():
        assert cases[cid].expected == pytest.approx(1 / np.sqrt(1 + mu**-2 + (rho / (mu * r)) ** 2), abs=1e-15)
