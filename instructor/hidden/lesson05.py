"""Hidden cases of lesson 05's checks (instructor only).

Random batches a learner cannot know: ``mu``, ``theta`` and ``g`` for the law (some clips held by
static friction, some sliding, none within a whisker of the boundary, where float32 round-off would
decide), random labels and predictions for the loss (multiples of 1/8, whose squares sum exactly
in float32, so any order of summation gives the same norm). Expected values come from the course's
``physics.AccelerationLaw`` and ``physics.loss``, computed in the grader.
"""

import numpy as np

from gradelib import physics
from gradelib.checks import Case


def _ramp_batch(rng, n: int, deg=(5.0, 40.0), mu=(0.0, 0.8)):
    """``(mu, theta)`` columns (float32): each clip clearly sliding (sin - mu cos >= 0.15) or clearly held (<= -0.05)."""
    out = []
    while len(out) < n:
        m, t = rng.uniform(*mu), np.deg2rad(rng.uniform(*deg))
        x = np.sin(t) - m * np.cos(t)
        if x >= 0.15 or x <= -0.05:
            out.append((m, t))
    pairs = np.array(out, dtype="float32")
    return pairs[:, :1], pairs[:, 1:]


def _law_reference(mu, th, g):
    return lambda: np.ravel(physics.evaluate_layer(physics.AccelerationLaw(g_init=g), mu, th)).astype(float)


def law_hidden() -> list:
    rng = np.random.default_rng(105)
    mu1, th1 = _ramp_batch(rng, 12)
    g1 = round(float(rng.uniform(4.0, 20.0)), 2)
    mu2, th2 = _ramp_batch(rng, 8, deg=(9.0, 21.0), mu=(0.1, 0.45))  # the homework's two inclines, pixels/frame^2 scale
    g2 = round(float(rng.uniform(10.0, 16.0)), 2)
    mu3, th3 = _ramp_batch(rng, 5)
    g3 = round(float(rng.uniform(1.0, 5.0)), 2)
    return [
        Case("law/random-batch", "", ("a", mu1, th1, g1), "g max(0, sin theta - mu cos theta) on a batch, theta in radians, g = g_init",
             hidden=True, reference=_law_reference(mu1, th1, g1)),
        Case("law/random-10-20", "", ("a", mu2, th2, g2), "g max(0, sin theta - mu cos theta) on a batch, theta in radians, g = g_init",
             hidden=True, reference=_law_reference(mu2, th2, g2)),
        Case("law/random-weight", "", ("a-weight", mu3, th3, g3), "the output must follow the weight g itself",
             hidden=True, reference=_law_reference(mu3, th3, g3)),
    ]


def _labels(rng, shape):
    return rng.integers(-40, 41, size=shape) / 8.0


def loss_hidden() -> list:
    rng = np.random.default_rng(205)
    y1, h1 = _labels(rng, (40, 1)), _labels(rng, (40, 1))
    y2, h2 = _labels(rng, 7), _labels(rng, 7)
    y3, h3 = _labels(rng, (12, 1)), _labels(rng, (12, 1))
    return [
        Case("loss/random-columns", "", ("value", y1, h1), "the L2 norm of the whole batch's error", kind="scalar", hidden=True,
             reference=lambda: physics.evaluate_loss(physics.loss, y1, h1)),
        Case("loss/random-flat", "", ("value", y2, h2), "the L2 norm of the whole batch's error", kind="scalar", hidden=True,
             reference=lambda: physics.evaluate_loss(physics.loss, y2, h2)),
        Case("loss/random-gradient", "", ("grad", y3, h3), "the gradient of the norm, (y_hat - y) / ||y_hat - y||", hidden=True,
             reference=lambda: np.ravel(physics.evaluate_loss_gradient(physics.loss, y3, h3)).astype(float)),
    ]


HIDDEN = {"check_acceleration_law": law_hidden, "check_loss": loss_hidden}
