"""Exercise checks of lesson 12: visible cases, hints, catalogued mistakes and forbidden references
(hidden cases: ``instructor/hidden/lesson12.py``)."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, Mistake, _recorded, diagnoses, forbids, run_check

forbids("check_beta_update", "gradelib.bandits.beta_update")
forbids("check_thompson_choice", "gradelib.bandits.thompson_choice")
forbids("check_crop_angle", "gradelib.gqcnn.grasp_angle", "gradelib.gqcnn._grasp_geometry")


def _pair(value):
    a, b = (float(v) for v in np.asarray(value, float).ravel())
    return np.array([a, b])


def beta_update_variant(alpha, beta, outcomes, *, swapped=False, prior=True, failures="n - s"):
    """``(alpha + s, beta + n - s)`` after ``n`` outcomes with ``s`` successes (numpy only, for the checks' mistakes).

    ``swapped`` counts the successes into ``beta``; ``prior=False`` restarts from ``Beta(1, 1)``;
    ``failures="n"`` adds the number of tests to ``beta``.
    """
    x = np.asarray(outcomes, dtype=float).ravel()
    s, n = float(x.sum()), float(x.size)
    a, b = (float(alpha), float(beta)) if prior else (1.0, 1.0)
    f = n - s if failures == "n - s" else n
    return np.array([a + f, b + s] if swapped else [a + s, b + f])


def _beta_update_cases() -> list:
    def case(cid, label, args, hint):
        return Case(cid, label, args, hint, expected=beta_update_variant(*args))

    return [
        case("beta/uniform", "uniform prior, 2 closures in 3 tests", (1.0, 1.0, [1, 0, 1]),
             "alpha counts the successes (closures), beta the failures: Beta(1 + 2, 1 + 1)"),
        case("beta/prior", "an informative prior is kept", (4.0, 2.0, [0, 0]),
             "add the counts to the prior's alpha and beta, do not restart from Beta(1, 1)"),
        case("beta/none", "no tests: the posterior is the prior", (2.5, 0.5, []),
             "with no outcomes nothing changes (and an empty list must not raise)"),
        case("beta/failures", "failures are n - s, not n", (1.0, 1.0, [1, 1, 1, 0]),
             "beta grows by the number of failures n - s, not by the number of tests n"),
        case("beta/verdicts", "verdicts as a boolean array", (2.0, 3.0, np.array([True, False, True, True, False])),
             "outcomes may be True/False verdicts (a numpy bool array): True is a closure, count it as 1"),
    ]


def _beta(**kw):
    return lambda alpha, beta, outcomes: beta_update_variant(alpha, beta, outcomes, **kw)


BETA_MISTAKES = (
    Mistake("swapped", "you counted the closures into beta and the failures into alpha: alpha + s, beta + (n - s), "
            "so that the mean alpha / (alpha + beta) is the success rate", _beta(swapped=True)),
    Mistake("prior-ignored", "you restarted from Beta(1, 1): add the counts to the prior's own alpha and beta",
            _beta(prior=False)),
    Mistake("tests-not-failures", "you added the number of tests n to beta: beta counts the failures, n - s",
            _beta(failures="n")),
)


def thompson_variant(alpha, beta, seed, *, draw="sample", order="alpha, beta", pick="max", rng="one") -> int:
    """Thompson sampling's pull with ``np.random.default_rng(seed)`` (numpy only, for the checks' mistakes).

    One draw ``theta_k ~ Beta(alpha_k, beta_k)`` per arm from one generator seeded once, the index of
    the largest. ``draw="mean"`` takes the posterior mean (greedy), ``order="beta, alpha"`` swaps
    the parameters, ``pick="min"`` the smallest draw, ``rng`` ``"per arm"`` (a generator reseeded for
    every arm), ``"fixed"`` (seed 0 whatever the seed) or ``"legacy"`` (``np.random.seed`` and the
    global ``np.random.beta``).
    """
    a, b = np.asarray(alpha, dtype=float), np.asarray(beta, dtype=float)
    if order != "alpha, beta":
        a, b = b, a
    if draw == "mean":
        theta = a / (a + b)
    elif rng == "per arm":
        theta = np.array([np.random.default_rng(seed).beta(x, y) for x, y in zip(a, b)])
    elif rng == "legacy":
        state = np.random.get_state()
        np.random.seed(seed)
        theta = np.random.beta(a, b)
        np.random.set_state(state)
    else:
        theta = np.random.default_rng(0 if rng == "fixed" else seed).beta(a, b)
    return int(np.argmin(theta) if pick == "min" else np.argmax(theta))


def _thompson(**kw):
    return lambda alpha, beta, seed: thompson_variant(alpha, beta, seed, **kw)


THOMPSON_MISTAKES = (
    Mistake("greedy", "you pulled the arm with the largest posterior mean: that is greedy and never explores; Thompson "
            "sampling pulls the largest DRAW, theta = rng.beta(alpha, beta)", _thompson(draw="mean")),
    Mistake("swapped", "you drew from Beta(beta, alpha): rng.beta takes (alpha, beta) in that order, and Beta(alpha, "
            "beta) has mean alpha / (alpha + beta)", _thompson(order="beta, alpha")),
    Mistake("argmin", "you pulled the arm with the smallest draw: pull the largest, np.argmax(theta)", _thompson(pick="min")),
    Mistake("reseeded-per-arm", "you reseeded the generator for every arm: all the arms then share one random number "
            "and their draws are not independent; seed once, rng = np.random.default_rng(seed), and draw every arm from it",
            _thompson(rng="per arm")),
    Mistake("seed-ignored", "your choice ignores the seed: make the generator from it, rng = np.random.default_rng(seed)",
            _thompson(rng="fixed")),
    Mistake("legacy", "you drew from numpy's global legacy generator (np.random.seed, np.random.beta): another stream; "
            "use rng = np.random.default_rng(seed) and rng.beta(alpha, beta)", _thompson(rng="legacy")),
)


def _telling_seed(alpha, beta, target: str, right, seeds=range(1, 400)) -> int:
    """A seed at which the mistake ``target`` pulls another arm than ``right`` and as few other mistakes as possible
    do (the first such seed): the case then tells that mistake apart."""
    impls = {m.name: m.impl for m in THOMPSON_MISTAKES}
    best = None
    for seed in seeds:
        want = right(alpha, beta, seed)
        if impls[target](alpha, beta, seed) == want:
            continue
        others = sum(impl(alpha, beta, seed) != want for name, impl in impls.items() if name != target)
        if best is None or others < best[0]:
            best = (others, seed)
            if others == 0:
                break
    return best[1]


TELLING_SEEDS = {"greedy": 23, "swapped": 1, "reseeded-per-arm": 75, "seed-ignored": 15, "legacy": 10}
"""The seed of each Thompson case: ``_telling_seed`` of its arms and mistake (searched once, 4 s; a test recomputes them)."""


def _thompson_cases() -> list:
    def right(a, b, s):
        return thompson_variant(a, b, s)

    def where(mistake, a, b):
        return TELLING_SEEDS[mistake]

    def case(cid, label, args, hint):
        return Case(cid, label, args, hint, kind="scalar", expected=right(*args))

    explore = ([30.0, 2.0], [10.0, 1.0])  # means 0.75 and 0.67: the uncertain arm's draw wins often
    three = ([3.0, 5.0, 2.0], [4.0, 2.0, 6.0])
    four = ([4.0, 6.0, 3.0, 5.0], [3.0, 5.0, 2.0, 4.0])
    five = ([2.0, 6.0, 2.5, 4.0, 1.5], [3.0, 4.0, 3.0, 5.0, 2.0])  # seed 0 draws arm 2 best, the means rank arm 1 first
    return [
        case("ts/sure", "one arm is surely best", ([1000.0, 1.0], [1.0, 1000.0], 0),
             "pull the arm with the largest sampled theta (Beta(1000, 1) draws are near 1)"),
        case("ts/explore", "an uncertain arm whose draw wins", (*explore, where("greedy", *explore)),
             "Thompson sampling pulls the largest DRAW theta_k ~ Beta(alpha_k, beta_k), not the largest posterior mean "
             "(that is greedy and never explores): rng = np.random.default_rng(seed); theta = rng.beta(alpha, beta)"),
        case("ts/order", "three arms", (*three, where("swapped", *three)),
             "rng.beta takes (alpha, beta) in that order: Beta(alpha, beta) has mean alpha / (alpha + beta)"),
        case("ts/one-generator", "four arms, one generator", (*four, where("reseeded-per-arm", *four)),
             "seed one generator once and draw every arm from it, in arm order (one call rng.beta(alpha, beta) does that)"),
        case("ts/seed", "the seed decides the draw", (*five, where("seed-ignored", *five)),
             "make the generator from the seed you are given: rng = np.random.default_rng(seed)"),
        case("ts/stream", "numpy's Generator, not the legacy functions", (*four, where("legacy", *four)),
             "use np.random.default_rng(seed) and its rng.beta, not np.random.seed with np.random.beta (another stream)"),
    ]


@_recorded
@diagnoses(*BETA_MISTAKES)
def check_beta_update(fn) -> CheckResult:
    """Check ``fn(alpha, beta, outcomes)`` -> ``(alpha', beta')``, the Beta posterior (lesson 12)."""
    return run_check("check_beta_update", lambda *args: _pair(fn(*args)), _beta_update_cases())


@_recorded
@diagnoses(*THOMPSON_MISTAKES)
def check_thompson_choice(fn) -> CheckResult:
    """Check ``fn(alpha, beta, seed)`` -> the arm Thompson sampling pulls with ``np.random.default_rng(seed)`` (lesson 12)."""
    return run_check("check_thompson_choice", lambda *args: int(fn(*args)), _thompson_cases())


def _wrap(angle) -> float:
    """An angle in (-pi, pi]."""
    a = float(np.asarray(angle, float).item())
    return float(np.pi - np.mod(np.pi - a, 2 * np.pi))


def crop_angle_variant(camera, center, axis, *, plane="image", units="radians", inverse="atan2", sign=1, order="dv, du") -> float:
    """``atan2(dv, du)`` of the jaw axis projected to pixels (numpy and ``camera.project`` only, for the checks' mistakes).

    Each keyword turns one classic mistake on: ``plane`` ``"table"`` (the table's x and y), ``"flat"``
    (the camera's y flip on the axis's x and y components, no projection), ``"normalised"``
    (normalised image coordinates, without ``fx`` and ``fy``); ``units="degrees"``;
    ``inverse="atan"`` (``arctan(dv / du)``, folded into (-pi/2, pi/2)); ``sign=-1`` (``v`` taken
    as up); ``order="du, dv"`` (``atan2(du, dv)``).
    """
    c, a = np.asarray(center, dtype=float), np.asarray(axis, dtype=float)
    if plane == "table":
        du, dv = a[0], a[1]
    elif plane == "flat":
        du, dv = a[0], -a[1]
    else:
        ends = np.stack([c, c + 0.01 * a])
        if plane == "normalised":
            P = camera.to_camera(ends)
            du, dv = P[1, :2] / P[1, 2] - P[0, :2] / P[0, 2]
        else:
            uv, _ = camera.project(ends)
            du, dv = uv[1] - uv[0]
    dv = sign * dv
    y, x = (dv, du) if order == "dv, du" else (du, dv)
    if inverse == "atan":
        angle = np.arctan(y / x) if x != 0 else np.pi / 2 * np.sign(y)
    else:
        angle = np.arctan2(y, x)
    return float(np.degrees(angle) if units == "degrees" else angle)


def _angle(**kw):
    return lambda camera, center, axis: crop_angle_variant(camera, center, axis, **kw)


CROP_MISTAKES = (
    Mistake("table-xy", "you took the angle of the axis on the table (its x and y): the crop turns by the angle in the "
            "IMAGE, atan2(dv, du) of the projected axis; the overhead camera's v points down the image, y_C = -y_W",
            _angle(plane="table")),
    Mistake("flat", "you flipped y but did not project: off the optical axis (and for a tilted axis) the image direction "
            "is not (x, -y) of the axis; project two points of the jaw line (camera.project) and take atan2 of their "
            "pixel difference", _angle(plane="flat")),
    Mistake("normalised", "you measured the angle in normalised image coordinates: pixels scale x by fx and y by fy, "
            "so with fx != fy the angle differs; take atan2(dv, du) of the pixel difference (camera.project)",
            _angle(plane="normalised")),
    Mistake("degrees", "your angle is in degrees: return radians (np.arctan2 gives them)", _angle(units="degrees")),
    Mistake("atan", "np.arctan(dv / du) folds the angle into (-pi/2, pi/2) and loses the axis's direction: use "
            "np.arctan2(dv, du)", _angle(inverse="atan")),
    Mistake("v-up", "your angle has the wrong sign: v points DOWN the image (rows), so the angle runs from +u toward "
            "+v, atan2(dv, du), clockwise on screen", _angle(sign=-1)),
    Mistake("swapped-arguments", "you called np.arctan2(du, dv): its arguments are (y, x), here (dv, du)",
            _angle(order="du, dv")),
)


def _crop_angle_cases() -> list:
    from .. import gqcnn

    cam = gqcnn.Camera.overhead(height=0.5, focal=500.0, size=160)
    side = gqcnn.Camera(520.0, 480.0, 70.0, 90.0, 160, 160, cam.pose)  # fx != fy, principal point off centre

    def case(cid, label, args, hint):
        return Case(cid, label, args, hint, kind="scalar", expected=_wrap(gqcnn.grasp_angle(*args)))

    c30 = (np.cos(np.radians(30)), np.sin(np.radians(30)), 0.0)
    tilted = (side, (0.03, 0.02, 0.05), (1 / np.sqrt(2), 0.0, 1 / np.sqrt(2)))
    return [
        case("angle/x", "jaw axis along +x of the table", (cam, (0.0, 0.0, 0.03), (1.0, 0.0, 0.0)),
             "the angle is atan2(dv, du) of the projected axis in pixels: u is the column (right), v the row (down)"),
        case("angle/y", "jaw axis along +y of the table", (cam, (0.0, 0.0, 0.03), (0.0, 1.0, 0.0)),
             "the overhead camera's y axis points DOWN the image and y_C = -y_W: a jaw axis along +y of the table points up "
             "the image, so dv < 0 (use the camera's projection, not the table's x and y)"),
        case("angle/30", "30 degrees in the table plane", (cam, (0.01, -0.01, 0.02), c30),
             "return radians (np.arctan2), not degrees"),
        case("angle/reversed", "the axis reversed", (cam, (0.0, 0.0, 0.03), (-1.0, 0.0, 0.0)),
             "the axis has a direction (contact 1 toward contact 2): use np.arctan2(dv, du), not np.arctan(dv / du), which "
             "folds the angle into (-pi/2, pi/2) and loses it"),
        case("angle/focal", "fx != fy, 30 degrees in the table plane", (side, (0.01, -0.01, 0.02), c30),
             "pixels scale the camera's x by fx and y by fy: with fx != fy the pixel angle is not the angle in normalised "
             "coordinates; take atan2 of the pixel difference of two projected points"),
        case("angle/tilted", "a tilted axis off the optical axis, fx != fy", tilted,
             "project two points of the jaw line, the centre and centre + t * axis (camera.project), and take atan2 of their "
             "pixel difference: off the optical axis a tilted axis does not project along its (x, y) components"),
    ]


@_recorded
@diagnoses(*CROP_MISTAKES)
def check_crop_angle(fn) -> CheckResult:
    """Check ``fn(camera, center, axis)`` -> the image angle (radians) that aligns the crop with the jaw axis (lesson 12).

    The angle of the projected jaw axis, ``atan2(dv, du)`` in pixels (``u`` right, ``v`` down), as
    :func:`gradelib.gqcnn.grasp_angle`; judged modulo a full turn.
    """
    return run_check("check_crop_angle", lambda *args: _wrap(fn(*args)), _crop_angle_cases())
