"""Exercise checks of lesson 08: visible cases, hints, catalogued mistakes and forbidden references
(hidden cases: ``instructor/hidden/lesson08.py``)."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, Mistake, _recorded, diagnoses, forbids, run_check

forbids("check_antipodal", "gradelib.planning.antipodal_pairs", "gradelib.closure.two_contact_force_closure",
        "gradelib.closure._two_contact_verdicts", "gradelib.metrics.two_contact_soft", "gradelib.metrics._pair_closure")


def antipodal_variant(p1, p2, n1_out, n2_out, mu, *, normal_sign=-1, second="opposite", threshold="atan", strict=True,
                      unit_normals=True, unit_line=True, test=(1, 2)) -> bool:
    """The squeeze test with outward normals (numpy only, for the checks and their catalogued mistakes).

    With the defaults: inward normals ``n = -n_out``, ``u`` the unit vector from ``p1`` to ``p2``,
    antipodal when ``n1 . u > cos(atan mu)`` and ``n2 . (-u) > cos(atan mu)``, the normals
    normalised first. Each keyword turns one classic mistake on: ``normal_sign=+1`` (the outward
    normals used as inward), ``second="same"`` (the second contact tested against ``u``, not
    ``-u``), ``threshold`` ``"0.5"`` (the textbook chapter's fixed 60-degree cone), ``"mu"`` (the
    half-angle taken as ``mu`` radians) or ``"degrees"`` (the angle in radians compared with
    ``atan(mu)`` in degrees), ``strict=False`` (the boundary counted in), ``unit_normals=False``,
    ``unit_line=False`` (``p2 - p1`` unnormalised) and ``test`` (which contacts are tested).
    """
    p1, p2, n1, n2 = (np.asarray(v, dtype=float) for v in (p1, p2, n1_out, n2_out))
    u = p2 - p1
    if unit_line:
        u = u / np.linalg.norm(u)
    if unit_normals:
        n1, n2 = n1 / np.linalg.norm(n1), n2 / np.linalg.norm(n2)
    n1, n2 = normal_sign * n1, normal_sign * n2
    d1, d2 = n1 @ u, n2 @ (-u if second == "opposite" else u)
    if threshold in ("mu", "degrees"):
        half = mu if threshold == "mu" else np.degrees(np.arctan(mu))
        a1, a2 = np.arccos(np.clip(d1, -1, 1)), np.arccos(np.clip(d2, -1, 1))
        inside = [a1 < half if strict else a1 <= half, a2 < half if strict else a2 <= half]
    else:
        limit = 0.5 if threshold == "0.5" else 1 / np.sqrt(1 + mu**2)
        inside = [d1 > limit if strict else d1 >= limit, d2 > limit if strict else d2 >= limit]
    return bool(all(inside[k - 1] for k in test))


def _tilted(deg: float, along: float, toward: float = 1.0) -> np.ndarray:
    """A unit vector ``deg`` degrees off ``along * x``, tilted toward ``toward * y``."""
    a = np.radians(deg)
    return np.array([along * np.cos(a), toward * np.sin(a), 0.0])


def _antipodal_cases() -> list:
    p1, p2 = np.array([-0.02, 0.0, 0.0]), np.array([0.02, 0.0, 0.0])  # u = +x: inward n1 ~ +x, inward n2 ~ -x

    def case(cid, label, n1_out, n2_out, mu, hint):
        args = (p1, p2, np.asarray(n1_out, float), np.asarray(n2_out, float), mu)
        return Case(cid, label, args, hint, kind="bool", expected=antipodal_variant(*args))

    return [
        case("anti/box", "opposite box faces", [-1, 0, 0], [1, 0, 0], 0.3,
             "flip the outward normals to inward ones, n = -n_out, and test n1 . u > cos(atan mu) at the first contact, "
             "n2 . (-u) > cos(atan mu) at the second"),
        case("anti/outward", "normals pointing at each other", [1, 0, 0], [-1, 0, 0], 0.3,
             "outward normals that point toward each other mean the line leaves the object at both contacts: not antipodal"),
        case("anti/same-side", "both outward normals along -x (a step, not opposite faces)", [-1, 0, 0], [-1, 0, 0], 0.3,
             "from the second contact the line points back toward the first, -u: the second inward normal must point "
             "along -u, n2 . (-u) > cos(atan mu)"),
        case("anti/toward-30", "normals toward each other, 30 degrees off", _tilted(30, 1), _tilted(30, -1), 0.3,
             "these outward normals point toward each other, 30 degrees off the line: the textbook chapter's test "
             "(dot > 0.5 with the raw normals) accepts them; inward normals point into the object"),
        case("anti/first-out", "20 degrees off at the first contact, mu = 0.3", _tilted(20, -1), [1, 0, 0], 0.3,
             "the cone half-angle is atan(mu) = 16.7 deg here, not a fixed 60 deg: 20 deg is outside"),
        case("anti/second-out", "20 degrees off at the second contact, mu = 0.3", [-1, 0, 0], _tilted(20, 1), 0.3,
             "test both contacts: the second contact's normal must lie inside its own cone about -u too"),
        case("anti/inside", "20 degrees off at both contacts, mu = 0.5", _tilted(20, -1), _tilted(20, 1, -1), 0.5,
             "atan(0.5) = 26.6 deg: 20 deg is inside the cone"),
        case("anti/textbook_mu_in", "35 degrees off, mu = 0.8", _tilted(35, -1), _tilted(35, 1), 0.8,
             "atan(0.8) = 38.7 deg: 35 deg is inside the cone (compare cosines, not mu)"),
        case("anti/textbook_mu_out", "45 degrees off, mu = 0.8", _tilted(45, -1), _tilted(45, 1, -1), 0.8,
             "atan(0.8) = 38.7 deg: 45 deg is outside (the half-angle is atan(mu), not mu radians = 45.8 deg, "
             "nor the textbook chapter's fixed threshold dot > 0.5, 60 deg)"),
        case("anti/frictionless", "on the cone's boundary (mu = 0)", [-1, 0, 0], [1, 0, 0], 0.0,
             "strictly inside: with mu = 0 the cone is its axis alone and a line on the boundary does not count "
             "(> cos(atan mu), not >=)"),
        case("anti/scaled", "normals that are not unit vectors", 0.5 * _tilted(20, -1), [3.0, 0.0, 0.0], 0.5,
             "normalise the normals (and the line p2 - p1) before comparing dot products with cos(atan mu)"),
    ]


def _variant(**kw):
    return lambda p1, p2, n1_out, n2_out, mu: antipodal_variant(p1, p2, n1_out, n2_out, mu, **kw)


MISTAKES = (
    Mistake("textbook", "this is the textbook chapter's test (dot1 = n1 . u > 0.5 and dot2 = n2 . (-u) > 0.5 on the "
            "normals as given): it treats outward normals as inward, so it accepts pairs whose normals point at each "
            "other, and its 0.5 is a fixed 60-degree cone, not atan(mu); with unoriented normals its recall is 1/4",
            _variant(normal_sign=1, threshold="0.5")),
    Mistake("outward-as-inward", "you used the outward normals as if they pointed into the object: the inward normal "
            "is n = -n_out, so test -n1_out . u > cos(atan mu) and n2_out . u > cos(atan mu)", _variant(normal_sign=1)),
    Mistake("fixed-cone", "your cone is the textbook chapter's fixed 60 degrees (dot > 0.5): its half-angle is atan(mu), "
            "compare with cos(atan mu) = 1 / sqrt(1 + mu^2)", _variant(threshold="0.5")),
    Mistake("mu-as-angle", "you took mu as the cone's half-angle: the half-angle is atan(mu) (mu = tan of the "
            "half-angle), so compare with cos(atan mu) = 1 / sqrt(1 + mu^2), not cos(mu)", _variant(threshold="mu")),
    Mistake("degrees", "you compared an angle in radians (np.arccos) with atan(mu) in degrees: keep both in radians",
            _variant(threshold="degrees")),
    Mistake("first-only", "you tested the first contact only: the second contact's normal must lie inside its cone "
            "about -u too", _variant(test=(1,))),
    Mistake("second-only", "you tested the second contact only: the first contact's normal must lie inside its cone "
            "about u too", _variant(test=(2,))),
    Mistake("same-direction", "you tested the second contact against u: from the second contact the line points "
            "back, -u, so test n2 . (-u) > cos(atan mu)", _variant(second="same")),
    Mistake("inclusive", "your test counts the cone's boundary in (>=): the line must lie strictly inside both cones, "
            "n . u > cos(atan mu)", _variant(strict=False)),
    Mistake("unnormalised-normals", "your normals are not normalised: divide each by its length before comparing "
            "n . u with cos(atan mu)", _variant(unit_normals=False)),
    Mistake("unnormalised-line", "your line direction is not a unit vector: u = (p2 - p1) / |p2 - p1|",
            _variant(unit_line=False)),
)


@_recorded
@diagnoses(*MISTAKES)
def check_antipodal(fn) -> CheckResult:
    """Check ``fn(p1, p2, n1_out, n2_out, mu)`` -> bool, the antipodal test with outward normals (lesson 08)."""
    return run_check("check_antipodal", fn, _antipodal_cases())
