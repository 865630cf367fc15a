"""Correct answers to problems 1-2 of the homework written the way its starter code is (issue 14).

Lists of numpy arrays in and out, ``friction_coeffs[i]`` indexed per contact, loops, the
starter's ``cross_matrix`` and ``compute_local_transformation`` helpers (with tangent axes that
differ from :func:`gradelib.geometry.contact_frame`), cvxpy with ``solver=cp.ECOS``, scipy's
``linprog``, and the starter's ``solve_socp(x, As, bs, cs, ds, F, g, h)`` helper (imported from
:mod:`gradelib.socp`). Each implements what the lessons ask (``k >= 1``, the rank test, the
``f_n >= 0`` push constraint, :class:`gradelib.socp.InfeasibleGraspError` for an infeasible grasp),
so ``tests/test_checks_starter.py`` requires full marks from every one of them.

``ANSWERS`` maps each check's name to its answers ``(label, function)``.
"""

import cvxpy as cp
import numpy as np
from scipy.optimize import linprog


# ---------------------------------------------------------------- helpers as in the starter code
def cross_matrix(x):
    """3-D: the skew matrix of x; 2-D: the 1 x 2 row (-x_y, x_x), so that cross_matrix(p) @ f = p x f."""
    D = x.shape[0]
    if D == 2:
        return np.array([[-x[1], x[0]]])
    return np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])


def compute_local_transformation(n):
    """Local contact frame -> object frame, columns (tangent axes, normal); tangents unlike gradelib's."""
    n = n / np.linalg.norm(n)
    if n.shape[0] == 2:
        return np.array([[n[1], n[0]], [-n[0], n[1]]])
    helper = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(helper, n)
    x = x / np.linalg.norm(x)
    y = np.cross(n, x)
    return np.column_stack((x, y, n))


def wrench_size(D):
    return 3 if D == 2 else 6


# ---------------------------------------------------------------- problem 1: wrenches and cones
def wrench(f, p):
    return np.concatenate((f, cross_matrix(p).dot(f)))


def wrench_loop(f, p):
    """Torque written out component by component."""
    if len(f) == 2:
        tau = [p[0] * f[1] - p[1] * f[0]]
    else:
        tau = [p[1] * f[2] - p[2] * f[1], p[2] * f[0] - p[0] * f[2], p[0] * f[1] - p[1] * f[0]]
    return np.array(list(f) + tau, dtype=float)


def cone_edges_rotated(f, mu):
    """Planar: f rotated by +-atan(mu) (edges as long as f). Spatial: a pyramid about a random tangent."""
    if mu == 0.0:
        return [f]
    D = f.shape[0]
    theta = np.arctan(mu)
    if D == 2:
        edges = []
        for a in (theta, -theta):
            R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            edges.append(R @ f)
        return edges
    normf = np.linalg.norm(f)
    fhat = f / normf
    v = np.random.default_rng(7).normal(size=3)
    u = v - v.dot(fhat) * fhat
    u = u / np.linalg.norm(u)
    w = np.cross(fhat, u)
    return [f + mu * normf * u, f - mu * normf * u, f + mu * normf * w, f - mu * normf * w]


def cone_edges_scaled(f, mu):
    """Planar: f +- mu |f| t, halved (any positive length spans the same cone). Spatial: a pyramid turned by 45 degrees."""
    f = np.asarray(f, dtype=float)
    if mu == 0:
        return np.array([f])
    normf = np.linalg.norm(f)
    if len(f) == 2:
        t = np.array([-f[1], f[0]]) / normf
        return 0.5 * np.array([f + mu * normf * t, f - mu * normf * t])
    T = compute_local_transformation(f)
    edges = []
    for j in range(4):
        a = np.pi / 4 + j * np.pi / 2
        edges.append((1 + j) * (f + mu * normf * (np.cos(a) * T[:, 0] + np.sin(a) * T[:, 1])))
    return np.array(edges)


# ---------------------------------------------------------------- problem 1: form and force closure
def form_closure_program(F):
    """The starter's program, filled in: rank test, then min 1'k s.t. F k = 0, k >= 1 with ECOS."""
    n, j = F.shape
    if np.linalg.matrix_rank(F) < n:
        return False
    k = cp.Variable(j)
    objective = cp.Minimize(cp.sum(k))
    constraints = [F @ k == 0, k >= 1]
    prob = cp.Problem(objective, constraints)
    prob.solve(verbose=False, solver=cp.ECOS)
    return prob.status not in ["infeasible", "unbounded"]


def form_closure_linprog(F):
    """The same test with scipy: linprog's default bounds are (0, None), so k >= 1 must be passed."""
    F = np.asarray(F, dtype=float)
    if np.linalg.matrix_rank(F) != F.shape[0]:
        return False
    res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), bounds=(1, None), method="highs")
    return bool(res.status == 0)


def is_in_form_closure(normals, points):
    j = len(normals)
    n = np.size(wrench(normals[0], points[0]))
    F = np.zeros((n, j))
    for i in range(j):
        F[:, i] = wrench(normals[i], points[i])
    return form_closure_program(F)


def is_in_form_closure_linprog(normals, points):
    columns = [wrench_loop(nrm, p) for nrm, p in zip(normals, points)]
    return form_closure_linprog(np.column_stack(columns))


def is_in_force_closure(forces, points, friction_coeffs):
    j = len(forces)
    n = np.size(wrench(forces[0], points[0]))
    F = np.zeros((n, 0))
    for i in range(j):
        edges = cone_edges_rotated(forces[i], friction_coeffs[i])
        for k in range(len(edges)):
            F = np.append(F, np.expand_dims(wrench(edges[k], points[i]), axis=0).T, axis=1)
    return form_closure_program(F)


def is_in_force_closure_linprog(forces, points, friction_coeffs):
    columns = []
    for i in range(len(forces)):
        for edge in cone_edges_scaled(forces[i], friction_coeffs[i]):
            columns.append(wrench_loop(edge, points[i]))
    return form_closure_linprog(np.array(columns).T)


# ---------------------------------------------------------------- problem 1 (vi): the square's minimum friction
def min_friction_closed_form(h, c, a):
    """f2 and f3 meet at (c, h); f1 at (a, 0) needs the line to it inside its cone: mu >= (c - a) / h."""
    run = c - a
    if run <= 0:
        return np.inf
    return run / h


def min_friction_bisection(h, c, a):
    """Bisection on the LP verdict for the square of figure 2 with f1 at (a, 0) (mu on f1 only)."""
    forces = [np.array([0.0, 1.0]), np.array([0.0, -1.0]), np.array([-1.0, 0.0])]
    points = [np.array([a, 0.0]), np.array([c, 1.0]), np.array([0.5, h])]
    closed = lambda mu: is_in_force_closure_linprog(forces, points, [mu, 0.0, 0.0])  # noqa: E731
    lo, hi = 0.0, 100.0
    if not closed(hi):
        return np.inf
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if closed(mid):
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


# ---------------------------------------------------------------- problem 2: grasp map and canonical form
def grasp_map(normals, points):
    blocks = []
    for n, p in zip(normals, points):
        T = compute_local_transformation(n)
        blocks.append(np.vstack((T, cross_matrix(p) @ T)))
    return np.hstack(blocks)


def socp_data_starter_order(grasp_normals, points, friction_coeffs, wrench_ext):
    """(As, bs, cs, ds, F, g, h) in solve_socp's order: square A_i with zero rows, scalar b_i, d_i."""
    D = points[0].shape[0]
    N = wrench_size(D)
    M = len(points)
    n = D * M + 1
    As, bs, cs, ds = [], [], [], []
    F = np.zeros((N, n))
    for i in range(M):
        A = np.zeros((n, n))  # friction cone ||f_t|| <= mu_i f_n
        for k in range(D - 1):
            A[D * i + k, D * i + k] = 1
        c = np.zeros(n)
        c[D * i + D - 1] = friction_coeffs[i]
        As.append(A), bs.append(0), cs.append(c), ds.append(0)
        A = np.zeros((n, n))  # epigraph ||f_i|| <= s
        A[D * i : D * i + D, D * i : D * i + D] = np.eye(D)
        c = np.zeros(n)
        c[-1] = 1
        As.append(A), bs.append(0), cs.append(c), ds.append(0)
        A = np.zeros((1, n))  # push ||0|| <= f_n
        c = np.zeros(n)
        c[D * i + D - 1] = 1
        As.append(A), bs.append(0), cs.append(c), ds.append(0)
        T = compute_local_transformation(grasp_normals[i])
        F[:, D * i : D * i + D] = np.vstack((T, cross_matrix(points[i]) @ T))
    h = np.zeros(n)
    h[-1] = 1
    g = -wrench_ext
    return As, bs, cs, ds, F, g, h


def socp_data_s_first(grasp_normals, points, friction_coeffs, wrench_ext):
    """(h, A, b, c, d, F, g) with x = [s; f], the push constraint only where mu_i = 0, and -F x = -g."""
    M, D = len(points), len(points[0])
    n = 1 + M * D
    h = np.zeros(n)
    h[0] = 1.0
    A, b, c, d = [], [], [], []
    for i in range(M):
        start = 1 + D * i
        Ai = np.zeros((D - 1, n))
        Ai[:, start : start + D - 1] = np.eye(D - 1)
        ci = np.zeros(n)
        ci[start + D - 1] = friction_coeffs[i]
        A.append(Ai), b.append(np.zeros(D - 1)), c.append(ci), d.append(0.0)
        Ai = np.zeros((D, n))
        Ai[:, start : start + D] = np.eye(D)
        ci = np.zeros(n)
        ci[0] = 1.0
        A.append(Ai), b.append(np.zeros(D)), c.append(ci), d.append(0.0)
        if friction_coeffs[i] == 0:
            ci = np.zeros(n)
            ci[start + D - 1] = 1.0
            A.append(np.zeros((0, n))), b.append(np.zeros(0)), c.append(ci), d.append(0.0)
    Phi = grasp_map(grasp_normals, points)
    F = -np.hstack([np.zeros((Phi.shape[0], 1)), Phi])
    return h, A, b, c, d, F, np.asarray(wrench_ext, dtype=float)


# ---------------------------------------------------------------- problem 2: grasp optimisation
def grasp_optimization(grasp_normals, points, friction_coeffs, wrench_ext):
    """The starter's function filled in, solved by gradelib.socp.solve_socp (raises InfeasibleGraspError)."""
    from gradelib.socp import solve_socp

    As, bs, cs, ds, F, g, h = socp_data_starter_order(grasp_normals, points, friction_coeffs, wrench_ext)
    D = points[0].shape[0]
    M = len(points)
    transformations = [compute_local_transformation(n) for n in grasp_normals]
    x = cp.Variable(D * M + 1)
    x = solve_socp(x, As, bs, cs, ds, F, g, h)
    f = x[:-1]
    F = f.reshape(M, D)
    forces = [T.dot(f) for T, f in zip(transformations, F)]
    return forces


def grasp_optimization_ecos(grasp_normals, points, friction_coeffs, wrench_ext):
    """Its own solve_socp with solver=cp.ECOS, returning None as the starter's does; None becomes the typed answer."""
    from gradelib.socp import InfeasibleGraspError

    def solve_socp(x, As, bs, cs, ds, F, g, h):
        constraints = [cp.SOC(c.T @ x + d, A @ x + b) for A, b, c, d in zip(As, bs, cs, ds)]
        prob = cp.Problem(cp.Minimize(h.T @ x), constraints + [F @ x == g])
        prob.solve(solver=cp.ECOS)
        if prob.status in ["infeasible", "unbounded"]:
            return None
        return x.value

    As, bs, cs, ds, F, g, h = socp_data_starter_order(grasp_normals, points, friction_coeffs, wrench_ext)
    D, M = points[0].shape[0], len(points)
    As = [A if A.shape[0] else np.zeros((1, A.shape[1])) for A in As]
    x = solve_socp(cp.Variable(D * M + 1), As, bs, cs, ds, F, g, h)
    if x is None:
        raise InfeasibleGraspError("no pushing forces balance wrench_ext", "infeasible")
    return [compute_local_transformation(n) @ x[D * i : D * i + D] for i, n in enumerate(grasp_normals)]


def grasp_optimization_world(grasp_normals, points, friction_coeffs, wrench_ext):
    """World-frame force variables, cones about the normals, cp.max of the norms, ECOS; returns an (M, d) array."""
    from gradelib.socp import InfeasibleGraspError

    M, D = len(points), len(points[0])
    f = cp.Variable((M, D))
    torque = 0
    constraints = []
    for i in range(M):
        n = grasp_normals[i] / np.linalg.norm(grasp_normals[i])
        fn = n @ f[i]
        constraints += [cp.norm(f[i] - fn * n) <= friction_coeffs[i] * fn, fn >= 0]
        torque = torque + cross_matrix(points[i]) @ f[i]
    constraints += [cp.sum(f, axis=0) + wrench_ext[:D] == 0, torque + wrench_ext[D:] == 0]
    prob = cp.Problem(cp.Minimize(cp.max(cp.hstack([cp.norm(f[i]) for i in range(M)]))), constraints)
    prob.solve(solver=cp.ECOS)
    if prob.status not in [cp.OPTIMAL, cp.OPTIMAL_INACCURATE]:
        raise InfeasibleGraspError("no admissible contact forces", prob.status)
    return f.value


def precompute_force_closure(grasp_normals, points, friction_coeffs):
    """The starter's function filled in: rows of F are the 12 (or 6) unit-wrench solutions; a list back."""
    D = points[0].shape[0]
    N = wrench_size(D)
    M = len(points)
    F = np.zeros((2 * N, M * D))
    temp = np.vstack((np.identity(N), -np.identity(N)))
    for i in range(2 * N):
        F[i, :] = np.reshape(grasp_optimization(grasp_normals, points, friction_coeffs, temp[i, :]), -1)

    def force_closure(wrench_ext):
        wrench_p = np.maximum(np.zeros(N), wrench_ext)
        wrench_n = np.maximum(np.zeros(N), -wrench_ext)
        f = np.hstack((wrench_p, wrench_n)) @ F
        return [f_i for f_i in f.reshape(M, D)]

    return force_closure


def precompute_force_closure_loop(grasp_normals, points, friction_coeffs):
    """A loop over signed unit wrenches with the world-frame solver; sums the solutions term by term."""
    N = wrench_size(len(points[0]))
    plus, minus = [], []
    for j in range(N):
        e = np.zeros(N)
        e[j] = 1.0
        plus.append(np.array(grasp_optimization_world(grasp_normals, points, friction_coeffs, e)))
        minus.append(np.array(grasp_optimization_world(grasp_normals, points, friction_coeffs, -e)))

    def force_closure(wrench_ext):
        total = np.zeros_like(plus[0])
        for j in range(N):
            if wrench_ext[j] > 0:
                total = total + wrench_ext[j] * plus[j]
            elif wrench_ext[j] < 0:
                total = total - wrench_ext[j] * minus[j]
        return total

    return force_closure


ANSWERS = {
    "check_wrench": [("cross_matrix", wrench), ("components", wrench_loop)],
    "check_cone_edges": [("rotate by atan(mu), list", cone_edges_rotated), ("scaled edges, turned pyramid", cone_edges_scaled)],
    "check_form_closure": [("cvxpy ECOS", is_in_form_closure), ("linprog k >= 1", is_in_form_closure_linprog)],
    "check_force_closure": [("cvxpy ECOS, friction_coeffs[i]", is_in_force_closure), ("linprog", is_in_force_closure_linprog)],
    "check_min_friction_square": [("closed form", min_friction_closed_form), ("bisection on the LP", min_friction_bisection)],
    "check_grasp_map": [("compute_local_transformation", grasp_map)],
    "check_canonical_form": [("solve_socp order", socp_data_starter_order), ("x = [s; f], -F", socp_data_s_first)],
    "check_grasp_optimization": [("gradelib.socp.solve_socp", grasp_optimization), ("own solve_socp, ECOS", grasp_optimization_ecos),
                                 ("world-frame forces, ECOS", grasp_optimization_world)],
    "check_precompute": [("starter F matrix, list", precompute_force_closure), ("loop", precompute_force_closure_loop)],
}


# ---------------------------------------------------------------- lesson 12 (not in the homework): plain-Python answers
def beta_update_loop(alpha, beta, outcomes):
    """Count closures into alpha and failures into beta, one outcome at a time."""
    for x in outcomes:
        if x:
            alpha = alpha + 1
        else:
            beta = beta + 1
    return alpha, beta


def thompson_choice_loop(alpha, beta, seed):
    """One Beta draw per arm from one generator, in arm order, then the index of the largest."""
    rng = np.random.default_rng(seed)
    best, best_theta = 0, -1.0
    for k in range(len(alpha)):
        theta = rng.beta(alpha[k], beta[k])
        if theta > best_theta:
            best, best_theta = k, theta
    return best


ANSWERS["check_beta_update"] = [("loop over outcomes", beta_update_loop)]
ANSWERS["check_thompson_choice"] = [("loop over arms", thompson_choice_loop)]


def crop_angle_two_points(camera, center, axis):
    """Project the centre and a point 1 cm along the jaw axis; the angle of the pixel difference."""
    c = np.asarray(center, dtype=float)
    a = np.asarray(axis, dtype=float)
    uv, _ = camera.project(np.array([c, c + 0.01 * a]))
    du, dv = uv[1] - uv[0]
    return np.arctan2(dv, du)


ANSWERS["check_crop_angle"] = [("project two points", crop_angle_two_points)]
