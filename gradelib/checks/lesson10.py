"""Exercise checks of lesson 10: visible cases, hints, catalogued mistakes and forbidden references
(hidden cases: ``instructor/hidden/lesson10.py``)."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, Mistake, _recorded, calling, diagnoses, forbids, run_check

_L_NAMES = ("gradelib.servo.interaction_matrix", "gradelib.servo.interaction_matrix_pixels", "gradelib.servo._stacked_L")
forbids("check_interaction_matrix", *_L_NAMES)
forbids("check_ibvs_step", "gradelib.servo.ibvs_step", *_L_NAMES)  # the exercise builds L from the learner's own matrix


# ------------------------------------------------------------------ exercise 1: the interaction matrix
def interaction_variant(x, y, Z, *, form="course", translation_sign=1, rotation_sign=1, depth=True) -> np.ndarray:
    """The (2, 6) interaction matrix of a point feature in normalised coordinates (numpy only).

    Rows ``(xdot, ydot)``, columns ``(v_x, v_y, v_z, w_x, w_y, w_z)``: ``[-1/Z, 0, x/Z, x y, -(1 + x^2), y]``
    and ``[0, -1/Z, y/Z, 1 + y^2, -x y, -x]``. Each keyword turns one classic mistake on:
    ``form="textbook"`` (the textbook chapter's matrix: its six rotation entries divided by ``Z``
    or ``Z^2``), ``translation_sign=-1`` / ``rotation_sign=-1`` (the sign convention of the
    point's motion reversed for the translation or the rotation columns), ``depth=False`` (no
    ``1/Z`` in the translation columns).
    """
    x, y, Z = float(x), float(y), float(Z)
    if form == "textbook":
        return np.array([[-1 / Z, 0, x / Z, x * y / Z, -(1 + x**2 / Z**2), y / Z],
                         [0, -1 / Z, y / Z, 1 + y**2 / Z**2, -x * y / Z**2, -x / Z]])
    inv = 1 / Z if depth else 1.0
    translation = translation_sign * np.array([[-inv, 0.0, x * inv], [0.0, -inv, y * inv]])
    rotation = rotation_sign * np.array([[x * y, -(1 + x * x), y], [1 + y * y, -x * y, -x]])
    return np.hstack([translation, rotation])


def _interaction_cases() -> list:
    from .. import servo

    def case(cid, label, args, hint):
        return Case(cid, label, args, hint, expected=servo.interaction_matrix(*args))

    return [
        case("L/centre", "feature at the image centre", (0.0, 0.0, 2.0),
             "translation columns: -1/Z on v_x (v_y), x/Z and y/Z on v_z; a point fixed in the world moves with "
             "-v - w x P in the camera frame"),
        case("L/published", "the published case (normalised)", (-0.375, -0.25, 2.0),
             "rotation columns carry no 1/Z: x y, -(1 + x^2), y and 1 + y^2, -x y, -x (the textbook divides them by Z)"),
        case("L/unit-depth", "a feature at depth 1", (0.1, 0.2, 1.0),
             "return a 2 x 6 array: rows (xdot, ydot), columns (v_x, v_y, v_z, w_x, w_y, w_z)"),
    ]


def _matrix(**kw):
    return lambda x, y, Z: interaction_variant(x, y, Z, **kw)


INTERACTION_MISTAKES = (
    Mistake("textbook", "your matrix has the textbook chapter's six wrong entries: its rotation columns divide by Z "
            "(x y / Z, -(1 + x^2 / Z^2), y / Z, 1 + y^2 / Z^2, -x y / Z^2, -x / Z); rotation does not depend on the "
            "depth: x y, -(1 + x^2), y and 1 + y^2, -x y, -x", _matrix(form="textbook")),
    Mistake("signs", "all your signs are reversed: a point fixed in the world moves with Pdot = -v - w x P in the "
            "camera frame (the camera moves, not the point)", _matrix(translation_sign=-1, rotation_sign=-1)),
    Mistake("translation-sign", "your translation columns have the wrong sign: Pdot = -v - w x P, so xdot has "
            "-v_x / Z and +x v_z / Z", _matrix(translation_sign=-1)),
    Mistake("rotation-sign", "your rotation columns have the wrong sign: Pdot = -v - w x P, so xdot has "
            "+x y w_x - (1 + x^2) w_y + y w_z", _matrix(rotation_sign=-1)),
    Mistake("no-depth", "your translation columns miss the 1/Z: -1/Z, 0, x/Z and 0, -1/Z, y/Z (only the translation "
            "depends on the depth)", _matrix(depth=False)),
    Mistake("transposed", "your matrix is transposed: it has 2 rows (xdot, ydot) and 6 columns (v_x, v_y, v_z, w_x, w_y, w_z)",
            lambda x, y, Z: interaction_variant(x, y, Z).T),
)


@_recorded
@diagnoses(*INTERACTION_MISTAKES)
def check_interaction_matrix(fn) -> CheckResult:
    """Check ``fn(x, y, Z)`` -> the (2, 6) interaction matrix in normalised coordinates (lesson 10)."""
    return run_check("check_interaction_matrix", fn, _interaction_cases())


# ------------------------------------------------------------------ exercise 2: one IBVS step
def ibvs_variant(s, s_star, Z, gain, *, matrix=None, at="s", error=1, use_gain=True, inverse="pinv", stacking="points",
                 depths="each") -> np.ndarray:
    """IBVS twist ``-gain L(s, Z)^+ (s - s*)`` with ``L`` stacked one 2 x 6 block per point (numpy only).

    ``matrix(x, y, Z)`` builds one block (default :func:`interaction_variant`). Each keyword turns a
    classic mistake on: ``at="s_star"`` (the matrix built at the goal features), ``error=-1`` (the
    textbook chapter's ``e = s* - s`` with the law ``-gain L^+ e``), ``use_gain=False``,
    ``inverse`` ``"transpose"`` (``L^T``) or ``"inv"`` (``np.linalg.inv``, which needs a square
    ``L``), ``stacking="xy"`` (the error as all ``x`` then all ``y``), ``depths="mean"`` (one depth
    for every point).
    """
    matrix = matrix or interaction_variant
    s, s_star, Z = np.asarray(s, float), np.asarray(s_star, float), np.asarray(Z, float)
    Zs = np.full(len(s), Z.mean()) if depths == "mean" else np.broadcast_to(Z, (len(s),))
    where = s if at == "s" else s_star
    L = np.vstack([matrix(x, y, z) for (x, y), z in zip(where, Zs)])
    e = error * (s - s_star)
    e = e.T.ravel() if stacking == "xy" else e.ravel()
    if inverse == "transpose":
        step = L.T @ e
    elif inverse == "inv":
        step = np.linalg.inv(L) @ e
    else:
        step = np.linalg.pinv(L) @ e
    return -(gain if use_gain else 1.0) * step


def _camera_features(X_WC, P_W):
    """Normalised features and depths of the world points ``P_W`` seen from the camera pose ``X_WC``."""
    X_CW = np.linalg.inv(X_WC)
    P = P_W @ X_CW[:3, :3].T + X_CW[:3, 3]
    return P[:, :2] / P[:, 2:], P[:, 2]


def ibvs_states() -> dict:
    """The fixed states the IBVS check judges: ``{name: (s, s_star, Z)}`` (lesson 10's targets, seen from off the goal)."""
    from .. import servo

    P3 = np.array([[0.1, 0.1, 0], [-0.1, 0.05, 0], [0.0, -0.12, 0]])
    P4 = np.array([[0.1, 0.1, 0], [-0.1, 0.05, 0], [0.0, -0.12, 0], [0.1, -0.1, 0]])
    X_star = servo.pose((np.pi, 0, 0), (0, 0, 1.0))
    states = {}
    for name, P, offset in (("three", P3, ((0.1, -0.05, 0.2), (0.05, 0.03, -0.1))),
                            ("four", P4, ((0.05, -0.05, 0.3), (0.03, 0.02, -0.05))),
                            ("tilted", P4, ((0.4, 0.3, 0.1), (0.1, -0.05, 0.45)))):  # closer and tilted: depths 0.39 to 0.50 m
        X = X_star @ servo.pose(*offset)
        s, Z = _camera_features(X, P)
        s_star, _ = _camera_features(X_star, P)
        states[name] = (s, s_star, Z)
    return states


def ibvs_reference(s, s_star, Z, gain) -> np.ndarray:
    """``-gain L(s, Z)^+ (s - s*)`` from the course's interaction matrix and ``numpy.linalg.pinv`` (not from
    :func:`gradelib.servo.ibvs_step`: an independent computation)."""
    from .. import servo

    L = np.vstack([servo.interaction_matrix(x, y, z) for (x, y), z in zip(s, Z)])
    return -gain * np.linalg.pinv(L) @ (np.asarray(s) - np.asarray(s_star)).ravel()


def _ibvs_cases() -> list:
    states = ibvs_states()

    def case(cid, label, name, gain, hint):
        s, s_star, Z = states[name]
        args = (s, s_star, Z, gain)
        return Case(cid, label, args, hint, expected=ibvs_reference(*args))

    return [
        case("ibvs/three", "three points (a square L)", "three", 1.0,
             "v = -lambda L^+ e with e = s - s* stacked (x1, y1, x2, y2, ...) and L the 2 x 6 blocks of the points stacked "
             "in the same order, each at the CURRENT feature (x_i, y_i) and its depth Z_i"),
        case("ibvs/four", "four points (8 x 6: the pseudo-inverse)", "four", 0.5,
             "eight rows and six columns: use the pseudo-inverse np.linalg.pinv(L) (np.linalg.inv needs a square matrix, "
             "L.T is not its inverse)"),
        case("ibvs/gain", "the same state at gain 2", "four", 2.0, "the twist is linear in the gain lambda: v = -lambda L^+ e"),
        case("ibvs/depths", "four points at different depths", "tilted", 1.0,
             "each point's block uses its own depth Z_i (not one depth for all), at the current features s (not the goal's s*)"),
    ]


def _step(**kw):
    return lambda s, s_star, Z, gain: ibvs_variant(s, s_star, Z, gain, **kw)


IBVS_MISTAKES = (
    Mistake("error-sign", "your twist has the opposite sign: e = s - s* and v = -lambda L^+ e (the textbook chapter's "
            "e = s* - s with this law, or -L, drives the error up)", _step(error=-1)),
    Mistake("textbook-L", "your interaction matrix has the textbook chapter's six wrong entries (rotation columns "
            "divided by Z): rotation does not depend on the depth, x y, -(1 + x^2), y and 1 + y^2, -x y, -x",
            _step(matrix=_matrix(form="textbook"))),
    Mistake("no-depth", "your interaction matrix misses the 1/Z of its translation columns: -1/Z, 0, x/Z and 0, -1/Z, y/Z",
            _step(matrix=_matrix(depth=False))),
    Mistake("at-goal", "you built L at the goal features s*: this exercise asks for L(s, Z), the current features with "
            "their current depths", _step(at="s_star")),
    Mistake("one-depth", "you used one depth for every point: each point's 2 x 6 block takes its own depth Z_i",
            _step(depths="mean")),
    Mistake("no-gain", "your twist ignores the gain: v = -lambda L^+ e", _step(use_gain=False)),
    Mistake("transpose", "you used L^T where the pseudo-inverse L^+ = np.linalg.pinv(L) belongs", _step(inverse="transpose")),
    Mistake("inverse", "np.linalg.inv needs a square L (three points): with four points L is 8 x 6, use np.linalg.pinv",
            _step(inverse="inv")),
    Mistake("xy-stacking", "your error is stacked as all x then all y: stack it per point, (x1, y1, x2, y2, ...), as the "
            "rows of L are ((s - s_star).ravel())", _step(stacking="xy")),
)


@_recorded
@diagnoses(*IBVS_MISTAKES)
def check_ibvs_step(fn) -> CheckResult:
    """Check ``fn(s, s_star, Z, gain)`` -> camera twist (6,) of IBVS (lesson 10).

    At fixed states, the twist is compared with ``-gain L(s, Z)^+ (s - s*)`` (:func:`ibvs_variant`):
    the interaction matrix at the current features with their depths, the pseudo-inverse.
    """
    answer = calling(fn, ("vectors", "vectors", "keep", "keep"))

    def twist(*args):
        out = np.asarray(answer(*args), dtype=float)
        return out.ravel() if out.size == 6 else out

    return run_check("check_ibvs_step", twist, _ibvs_cases())
