"""Exercise checks of lesson 07: visible cases, hints, catalogued mistakes and forbidden references
(hidden cases: ``instructor/hidden/lesson07.py``)."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, Mistake, _recorded, diagnoses, forbids, run_check

forbids("check_grasp_frame", "gradelib.planning.grasp_frame")


def grasp_frame_variant(c1, c2, com, *, handed=1, order="course", rows=False, unit_y=True, orthogonalise=True, z_sign=1,
                        origin="mid", fallback="down", fallback_orthogonal=True) -> np.ndarray:
    """The course's grasp frame (numpy only, for the checks and their catalogued mistakes).

    With the defaults it is :func:`gradelib.planning.grasp_frame`: origin at the midpoint, ``y``
    from ``c1`` to ``c2``, ``z`` toward the centre of mass with its ``y`` component removed (the
    downward direction, its ``y`` component removed, when that vanishes), ``x = y x z``. Each
    keyword turns one classic mistake on: ``handed=-1`` (``x = z x y``), ``order="textbook"``
    (the textbook chapter's order: ``z`` along the contact line, ``y`` toward the centre of mass),
    ``rows`` (the axes as the rotation's rows), ``unit_y=False``, ``orthogonalise=False``,
    ``z_sign=-1`` (away from the centre of mass), ``origin="c1"``, ``fallback`` ``"none"`` (a zero
    norm divided: NaN), ``"up"``, and ``fallback_orthogonal=False``.
    """
    c1, c2, com = (np.asarray(v, dtype=float) for v in (c1, c2, com))
    d = c2 - c1
    y = d / np.linalg.norm(d)
    mid = (c1 + c2) / 2
    z = z_sign * (com - mid)
    if orthogonalise:
        z = z - (z @ y) * y
    if np.linalg.norm(z) < 1e-9 and fallback != "none":
        z = np.array([0.0, 0.0, -1.0 if fallback == "down" else 1.0])
        if fallback_orthogonal:
            z = z - (z @ y) * y
    with np.errstate(invalid="ignore", divide="ignore"):
        z = z / np.linalg.norm(z)
    if not unit_y:
        y = d
    if order == "textbook":
        y, z = z, y
    x = handed * np.cross(y, z)
    R = np.stack([x, y, z], axis=1)
    X = np.eye(4)
    X[:3, :3] = R.T if rows else R
    X[:3, 3] = c1 if origin == "c1" else mid
    return X


PARTS = {"origin": (slice(0, 3), 3), "y": (slice(0, 3), 1), "z": (slice(0, 3), 2)}


def frame_part(X, part: str) -> np.ndarray:
    """The part of a 4x4 grasp frame that a case judges: its origin, ``y`` or ``z`` column, or all of it."""
    X = np.asarray(X, dtype=float)
    if X.shape != (4, 4):
        raise ValueError(f"a grasp frame is a 4 x 4 homogeneous transform [[R, p], [0, 0, 0, 1]], got shape {X.shape}")
    return X[PARTS[part]] if part in PARTS else X


def _grasp_frame_cases() -> list:
    rng = np.random.default_rng(107)
    c1, c2, com = rng.normal(size=(3, 3)).round(3)
    simple = (np.array([0.0, -0.02, 0.05]), np.array([0.0, 0.02, 0.05]), np.zeros(3))
    on_line = (np.array([-0.02, 0.0, 0.05]), np.array([0.02, 0.0, 0.05]), np.array([0.01, 0.0, 0.05]))
    tilted = (np.array([-0.02, 0.01, 0.04]), np.array([0.02, -0.01, 0.06]), np.array([0.0, 0.0, 0.05]))  # com at the midpoint
    ints = (np.array([0, -2, 5]), np.array([3, 2, 5]), np.array([1, 0, -4]))  # centimetres, integer arrays

    def case(cid, label, part, args, hint):
        return Case(cid, label, (part, *args), hint, expected=frame_part(grasp_frame_variant(*args), part))

    return [
        case("frame/origin", "origin at the midpoint", "origin", simple, "the frame's origin is the midpoint (c1 + c2) / 2 of the two contacts"),
        case("frame/y", "y along the contact line", "y", (c1, c2, com),
             "y = (c2 - c1) / |c2 - c1|: a unit vector from the first contact to the second, the rotation's second column"),
        case("frame/z", "z toward the centre of mass", "z", (c1, c2, com),
             "z points from the midpoint toward the centre of mass with its y component removed, z - (z . y) y, "
             "normalised: the rotation's third column"),
        case("frame/full", "a right-handed rotation", "full", (c1, c2, com),
             "the columns of R are x, y, z with x = y cross z (np.cross(y, z), not z cross y): determinant +1"),
        case("frame/integers", "integer coordinates", "full", ints,
             "integer inputs must give the same frame: convert with np.asarray(c, dtype=float) before dividing "
             "(an in-place /= on an integer array raises)"),
        case("frame/degenerate", "centre of mass on the contact line", "full", on_line,
             "z - (z . y) y is zero here: fall back to the most downward direction orthogonal to y, (0, 0, -1) with its y "
             "component removed, instead of dividing by a zero norm (the textbook chapter's frame turns NaN this way)"),
        case("frame/degenerate-tilted", "centre of mass at the midpoint, tilted line", "full", tilted,
             "the fallback (0, 0, -1) must be made orthogonal to y too: (0, 0, -1) - ((0, 0, -1) . y) y, then normalised"),
    ]


MISTAKES = (
    Mistake("no-fallback", "your frame is NaN when the centre of mass lies on the contact line: z - (z . y) y is zero "
            "there, and dividing by its norm is what makes the textbook chapter's frame NaN; fall back to the most "
            "downward direction orthogonal to y, (0, 0, -1) with its y component removed",
            lambda c1, c2, com: grasp_frame_variant(c1, c2, com, fallback="none")),
    Mistake("up-fallback", "your fallback approaches from below: when the centre of mass is on the contact line use "
            "the most downward direction orthogonal to y, (0, 0, -1) with its y component removed, not (0, 0, +1)",
            lambda c1, c2, com: grasp_frame_variant(c1, c2, com, fallback="up")),
    Mistake("fallback-not-orthogonal", "your fallback is not orthogonal to y: on a tilted contact line remove the "
            "y component of (0, 0, -1) too, (0, 0, -1) - ((0, 0, -1) . y) y, then normalise",
            lambda c1, c2, com: grasp_frame_variant(c1, c2, com, fallback_orthogonal=False)),
    Mistake("left-handed", "your frame is left-handed: x = z cross y gives determinant -1; use x = y cross z "
            "(np.cross(y, z))", lambda c1, c2, com: grasp_frame_variant(c1, c2, com, handed=-1)),
    Mistake("textbook-order", "your axes are in the textbook chapter's order (z along the contact line, y toward the "
            "centre of mass): here y runs along the contact line from c1 to c2 and z is the approach toward the centre of mass",
            lambda c1, c2, com: grasp_frame_variant(c1, c2, com, order="textbook")),
    Mistake("rows", "you put the axes in the rotation's rows: x, y and z are its columns, "
            "R = np.stack([x, y, z], axis=1) (np.array([x, y, z]).T)",
            lambda c1, c2, com: grasp_frame_variant(c1, c2, com, rows=True)),
    Mistake("y-reversed", "your y runs from c2 to c1: it goes from the first contact to the second, (c2 - c1) / |c2 - c1|",
            lambda c1, c2, com: grasp_frame_variant(c2, c1, com)),
    Mistake("y-not-unit", "your y is not a unit vector: divide c2 - c1 by its length",
            lambda c1, c2, com: grasp_frame_variant(c1, c2, com, unit_y=False)),
    Mistake("z-not-orthogonal", "your z is not orthogonal to y: remove its y component, z - (z . y) y, before normalising",
            lambda c1, c2, com: grasp_frame_variant(c1, c2, com, orthogonalise=False)),
    Mistake("z-away", "your z points away from the centre of mass: the approach runs from the midpoint toward it, com - mid",
            lambda c1, c2, com: grasp_frame_variant(c1, c2, com, z_sign=-1)),
    Mistake("origin-c1", "your origin is the first contact: the frame sits at the midpoint (c1 + c2) / 2",
            lambda c1, c2, com: grasp_frame_variant(c1, c2, com, origin="c1")),
)


@_recorded
@diagnoses(*MISTAKES)
def check_grasp_frame(fn) -> CheckResult:
    """Check ``fn(c1, c2, com)`` -> the 4x4 parallel-jaw grasp frame (lesson 07).

    Each case judges one part of the returned frame (its origin, ``y`` or ``z`` column, or all of
    it) against :func:`grasp_frame_variant` with its defaults (the course's
    :func:`gradelib.planning.grasp_frame`).
    """
    return run_check("check_grasp_frame", lambda part, *args: frame_part(fn(*args), part), _grasp_frame_cases())
