"""Exercise checks of lesson 10: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, _run_split, run_check

def _interaction_cases() -> list:
    from .. import servo

    def matrix(args, expected):
        return lambda fn: bool(np.allclose(np.asarray(fn(*args), float), expected, atol=1e-9))

    rng = np.random.default_rng(110)
    x, y, Z = rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(0.5, 3.0)
    return [
        Case("L/centre", "feature at the image centre", (), "translation rows: -1/Z on v_x (v_y), x/Z and y/Z on v_z",
             judge=matrix((0.0, 0.0, 2.0), servo.interaction_matrix(0.0, 0.0, 2.0))),
        Case("L/published", "the published case (normalised)", (),
             "rotation columns carry no 1/Z: x y, -(1 + x^2), y and 1 + y^2, -x y, -x (the textbook divides them by Z)",
             judge=matrix((-0.375, -0.25, 2.0), servo.interaction_matrix(-0.375, -0.25, 2.0))),
        Case("L/shape", "shape (2, 6)", (), "return a 2 x 6 array: rows (xdot, ydot), columns (v_x, v_y, v_z, w_x, w_y, w_z)",
             judge=lambda fn: np.shape(fn(0.1, 0.2, 1.0)) == (2, 6)),
        Case("L/random", "", (x, y, Z), "check your matrix against finite differences of the projection", hidden=True,
             reference=lambda: servo.interaction_matrix(x, y, Z)),
    ]


def check_interaction_matrix(fn) -> CheckResult:
    """Check ``fn(x, y, Z)`` -> the (2, 6) interaction matrix in normalised coordinates (lesson 10)."""
    return _run_split("check_interaction_matrix", _interaction_cases(), lambda: fn, fn)


def _ibvs_cases() -> list:
    from .. import servo

    P_W = np.array([[0.1, 0.1, 0], [-0.1, 0.05, 0], [0.0, -0.12, 0], [0.1, -0.1, 0]])
    X_star = servo.pose((np.pi, 0, 0), (0, 0, 1.0))
    X0 = X_star @ servo.pose((0.05, -0.05, 0.3), (0.03, 0.02, -0.05))

    def camera(X):
        Xi = np.linalg.inv(X)
        return P_W @ Xi[:3, :3].T + Xi[:3, 3]

    P0, Ps = camera(X0), camera(X_star)
    s, s_star = servo.project(P0), servo.project(Ps)

    def decreases(fn):
        twist = np.asarray(fn(s, s_star, P0[:, 2], 1.0), float)
        L = np.vstack([servo.interaction_matrix(x, y, z) for (x, y), z in zip(s, P0[:, 2])])
        return twist.shape == (6,) and float((s - s_star).ravel() @ (L @ twist)) < 0

    def gain(fn):
        a = np.asarray(fn(s, s_star, P0[:, 2], 1.0), float)
        b = np.asarray(fn(s, s_star, P0[:, 2], 2.0), float)
        return bool(np.allclose(b, 2 * a))

    def converges(fn):
        X = X0.copy()
        for _ in range(400):
            P = camera(X)
            X = X @ servo.twist_exp(np.asarray(fn(servo.project(P), s_star, P[:, 2], 1.0), float), 0.02)
        return float(np.abs(servo.project(camera(X)) - s_star).max()) < 1e-4

    return [
        Case("ibvs/sign", "the error shrinks", (), "e = s - s*, v = -gain L^+ e (the textbook's e = s* - s with this sign drives the error up)",
             judge=decreases),
        Case("ibvs/gain", "proportional to the gain", (), "the twist is linear in the gain lambda", judge=gain),
        Case("ibvs/converges", "four points converge", (), "stack one 2 x 6 matrix per point and use the pseudo-inverse np.linalg.pinv",
             judge=converges),
    ]


def check_ibvs_step(fn) -> CheckResult:
    """Check ``fn(s, s_star, Z, gain)`` -> camera twist (6,) of IBVS (lesson 10)."""
    return run_check("check_ibvs_step", lambda: fn, _ibvs_cases())
