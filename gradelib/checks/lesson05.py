"""Exercise checks of lesson 05: visible cases, hints, catalogued mistakes and the check functions.

Each check runs a small probe on the learner's Keras object (a layer class, a loss function, a
model builder) and judges what it returns: numbers for the law and the loss, yes/no properties for
the model. Returned values let the diagnosis tell the catalogued mistakes apart (the law with
degrees returns other accelerations than the unclamped law). Hidden cases (random batches of
``mu``, ``theta``, ``g`` and of labels) are in the instructor's ``instructor/hidden/lesson05.py``.
TensorFlow is imported only when a check runs.
"""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, Mistake, _recorded, diagnoses, forbids, run_check

forbids("check_acceleration_law", "gradelib.physics.AccelerationLaw")
forbids("check_loss", "gradelib.physics.loss", "gradelib.physics.hinge_loss", "gradelib.physics.batch_l2",
        "gradelib.phys101.expected_batch_l2")
forbids("check_model", "gradelib.physics.build_model", "gradelib.physics.build_baseline_model", "gradelib.physics.build_object_model",
        "gradelib.physics.nonneg_copy")


# ---------------------------------------------------------------- exercise 1: the law as a Keras layer
def _takes_g_init(layer_cls) -> bool:
    """Whether the layer's constructor names a ``g_init`` argument (the lesson's form)."""
    import inspect

    try:
        target = layer_cls.__init__ if isinstance(layer_cls, type) else layer_cls
        params = inspect.signature(target).parameters
    except (TypeError, ValueError):
        return False
    return "g_init" in params


def _g_weight(layer):
    """The layer's weight ``g``: the one named ``g``, else its only weight (None if neither)."""
    weights = list(layer.weights)
    named = [w for w in weights if str(w.name).split("/")[-1].split(":")[0] == "g"]
    return named[0] if len(named) == 1 else (weights[0] if len(weights) == 1 else None)


def _set_g(layer, g: float, mu, th):
    from .. import physics

    physics.evaluate_layer(layer, mu, th)  # builds it
    w = _g_weight(layer)
    if w is None:
        raise ValueError("the layer has no weight named 'g' to set: create g in build() with self.add_weight(name='g', ...)")
    w.assign(np.full(tuple(w.shape), g, dtype="float32"))
    return layer


def _law_layer(layer_cls, g: float, mu, th):
    """A built instance of ``layer_cls`` whose ``g`` is ``g``.

    With a ``g_init`` argument (the lesson's form) the layer is constructed with ``g_init=g``;
    without one (the homework's starter, ``AccelerationLaw(**kwargs)`` with ``g`` starting at 16)
    it is constructed bare, built on ``[mu, th]``, and ``g`` is set through its weight.
    """
    if _takes_g_init(layer_cls):
        return layer_cls(g_init=g)
    return _set_g(layer_cls(), g, mu, th)


def _law_probe(layer_cls):
    """What the law cases ask of a layer class: ``("a", mu, th, g)`` the accelerations (float64, flat),
    ``("a-weight", mu, th, g)`` the same after setting the weight ``g`` itself (the layer built at its
    default), ``("g-trainable",)`` whether ``g`` is a trainable weight."""
    from .. import physics

    def probe(what, mu=((0.1,),), th=((0.35,),), g=9.81):
        if what == "a":
            layer = _law_layer(layer_cls, g, mu, th)
        elif what == "a-weight":
            layer = _set_g(layer_cls(), g, mu, th)
        elif what == "g-trainable":
            layer = _law_layer(layer_cls, 9.81, mu, th)
            physics.evaluate_layer(layer, mu, th)
            w = _g_weight(layer)
            return bool(w is not None and any(v is w for v in layer.trainable_weights))
        else:
            raise ValueError(f"unknown probe {what!r}")
        return np.ravel(physics.evaluate_layer(layer, mu, th)).astype(float)

    return probe


def law_value(mu, th, g) -> np.ndarray:
    """``g max(0, sin theta - mu cos theta)`` in float64 on the float32 inputs the layer receives."""
    mu, th = (np.asarray(x, dtype="float32").astype(float).ravel() for x in (mu, th))
    return float(np.float32(g)) * np.maximum(0.0, np.sin(th) - mu * np.cos(th))


def _col(values) -> np.ndarray:
    return np.asarray(values, dtype="float32").reshape(-1, 1)


def _law_cases() -> list:
    th10, th20, th30 = np.deg2rad([10.0, 20.0, 30.0])
    one = (_col([0.2]), _col([th20]))
    held = (_col([0.3, 0.1]), _col([th10, th10]))  # tan 10 deg = 0.176: the first is held, the second slides
    batch = (_col([0.0, 0.25, 0.5]), _col([th20, th30, th10]))
    small = (_col([0.1]), _col([th20]))

    def case(cid, label, args, hint):
        what, mu, th, g = args
        return Case(cid, label, args, hint, expected=law_value(mu, th, g))

    return [
        case("law/20deg", "theta = 20 deg, mu = 0.2", ("a", *one, 9.81),
             "a = g (sin theta - mu cos theta) with theta in radians (keras.ops.sin takes radians; the inputs are radians already): 1.5115 m/s^2"),
        case("law/held", "held: theta = 10 deg, mu = 0.3 (a = 0)", ("a", *held, 9.81),
             "static friction holds an object with mu >= tan theta: it does not move, a = 0, neither negative nor positive"),
        case("law/batch", "a batch of three (10, 20, 30 deg)", ("a", *batch, 9.81),
             "the layer must work on (batch, 1) tensors, each row its own mu and theta: use keras.ops, not math or numpy"),
        Case("law/g-trainable", "g is a trainable weight", ("g-trainable",),
             "create g in build() with self.add_weight(name='g', trainable=True): the real labels are in pixels/frame^2, so g is learned",
             kind="bool", expected=True),
        case("law/g-init", "g starts at g_init (2.0)", ("a", *small, 2.0),
             "initialise g from the g_init argument: keras.initializers.Constant(self.g_init)"),
        case("law/g-weight", "the weight g scales a (set to 3.0)", ("a-weight", *small, 3.0),
             "multiply by the weight self.g itself, not by a constant such as 16 or 9.81: the output must follow the weight"),
    ]


def _law_class(formula, g_init_arg=True, trainable=True, start=None, plain=False):
    """A mistaken law layer (built lazily, TensorFlow imported on the first call): ``formula(ops, g, mu, theta)``."""
    cache = {}

    def make():
        if "cls" not in cache:
            from .. import physics

            keras, _ = physics._keras()

            class MistakenLaw(keras.layers.Layer):
                def __init__(self, g_init=16.0, **kwargs):
                    super().__init__(**kwargs)
                    self.g_init = g_init

                def build(self, input_shape):
                    if plain:
                        self.g = float(self.g_init)
                        return
                    init = self.g_init if start is None else start
                    self.g = self.add_weight(name="g", shape=(), initializer=keras.initializers.Constant(init), trainable=trainable)

                def call(self, inputs):
                    mu, theta = inputs
                    return formula(keras.ops, self.g, mu, theta)

            cache["cls"] = MistakenLaw
        return cache["cls"]

    if g_init_arg:
        def layer(g_init=9.81, **kwargs):
            return make()(g_init=g_init, **kwargs)
    else:
        def layer(**kwargs):  # the homework's starter: AccelerationLaw(**kwargs), g starting at 16
            return make()(**kwargs)
    return layer


def _clamped(ops, g, x):
    return ops.relu(g * x)


DEGREES = Mistake("degrees", "you converted theta from degrees to radians (theta * pi / 180), but it arrives in radians: "
                  "use keras.ops.sin(theta) and keras.ops.cos(theta) as they are",
                  _law_class(lambda ops, g, mu, th: _clamped(ops, g, ops.sin(th * np.pi / 180) - mu * ops.cos(th * np.pi / 180))))
TO_DEGREES = Mistake("to degrees", "you converted theta to degrees (theta * 180 / pi) before the sine: keras.ops.sin and "
                     "keras.ops.cos take radians, which theta already is",
                     _law_class(lambda ops, g, mu, th: _clamped(ops, g, ops.sin(th * 180 / np.pi) - mu * ops.cos(th * 180 / np.pi))))
NO_CLAMP = Mistake("no clamp", "your law is not clamped: the homework's g (sin theta - mu cos theta) is negative when static friction "
                   "holds the object (mu >= tan theta), which then does not move: return g max(0, sin theta - mu cos theta)",
                   _law_class(lambda ops, g, mu, th: g * (ops.sin(th) - mu * ops.cos(th))))
ABS_CLAMP = Mistake("abs", "you took the absolute value: a held object (mu >= tan theta) has a = 0, not |g (sin theta - mu cos theta)|: "
                    "clamp with max(0, .)",
                    _law_class(lambda ops, g, mu, th: ops.abs(g * (ops.sin(th) - mu * ops.cos(th)))))
PLUS = Mistake("friction adds", "friction opposes the slide: a = g (sin theta - mu cos theta), minus, not plus",
               _law_class(lambda ops, g, mu, th: _clamped(ops, g, ops.sin(th) + mu * ops.cos(th))))
FLIPPED = Mistake("sign flipped", "your law has the opposite sign, g (mu cos theta - sin theta): gravity's pull along the incline "
                  "is g sin theta, friction takes away mu g cos theta",
                  _law_class(lambda ops, g, mu, th: _clamped(ops, g, mu * ops.cos(th) - ops.sin(th))))
SWAPPED = Mistake("sin and cos swapped", "you swapped sin and cos: the pull along the incline is g sin theta, the normal force "
                  "(which friction multiplies) g cos theta",
                  _law_class(lambda ops, g, mu, th: _clamped(ops, g, ops.cos(th) - mu * ops.sin(th))))
G_FROZEN = Mistake("g not trainable", "your g is a weight but not a trainable one (trainable=False): on the real labels "
                   "(pixels/frame^2) g must be learned",
                   _law_class(lambda ops, g, mu, th: _clamped(ops, g, ops.sin(th) - mu * ops.cos(th)), trainable=False))
G_PLAIN = Mistake("g a number", "your g is a plain number, not a weight: create it in build() with self.add_weight(name='g', "
                  "trainable=True), so that training can learn it",
                  _law_class(lambda ops, g, mu, th: _clamped(ops, g, ops.sin(th) - mu * ops.cos(th)), plain=True))
G_INIT_IGNORED = Mistake("g_init ignored", "your g does not start at g_init: it starts at 9.81 whatever g_init says; initialise it "
                         "with keras.initializers.Constant(self.g_init)",
                         _law_class(lambda ops, g, mu, th: _clamped(ops, g, ops.sin(th) - mu * ops.cos(th)), start=9.81))
G_CONSTANT = Mistake("constant g", "your law multiplies by the constant 9.81, not by the weight self.g: the weight then changes "
                     "nothing, and neither g_init nor training moves the output",
                     _law_class(lambda ops, g, mu, th: _clamped(ops, 9.81, ops.sin(th) - mu * ops.cos(th))))
G_CONSTANT_16 = Mistake("constant 16", "your law multiplies by the constant 16 (the starter's initial g), not by the weight self.g: "
                        "the weight then changes nothing, and training cannot move the output",
                        _law_class(lambda ops, g, mu, th: _clamped(ops, 16.0, ops.sin(th) - mu * ops.cos(th)), g_init_arg=False))

LAW_MISTAKES = (DEGREES, TO_DEGREES, NO_CLAMP, ABS_CLAMP, PLUS, FLIPPED, SWAPPED, G_FROZEN, G_PLAIN, G_INIT_IGNORED, G_CONSTANT,
                G_CONSTANT_16)


@_recorded
@diagnoses(*LAW_MISTAKES)
def check_acceleration_law(layer_class) -> CheckResult:
    """Check a Keras layer class computing the ramp law (lesson 05).

    The layer takes ``[mu, theta]`` (radians) and returns ``g max(0, sin theta - mu cos theta)``: the
    case "held" has ``mu > tan theta`` (label 0), so the homework's unclamped formula fails it;
    ``keras.ops.relu`` and ``keras.ops.maximum(0, .)`` both pass. The layer may take a ``g_init``
    argument (the lesson's ``layer_class(g_init=...)``) or none (the homework's starter
    ``AccelerationLaw(**kwargs)``, ``g`` starting at 16): then ``g`` is set through the layer's
    weight named ``g`` (or its only weight), of any shape (``()`` or the starter's ``(1,)``).
    """
    return run_check("check_acceleration_law", _law_probe(layer_class), _law_cases())


# ---------------------------------------------------------------- exercise 2: the loss
def _loss_probe(fn):
    """``("value", y, y_hat)`` the loss (a float), ``("grad", y, y_hat)`` its gradient in ``y_hat`` (flat),
    ``("zero", y)`` at zero error: (value below 2e-3, that is a constant under the root of at most about 1e-6 (Keras'
    epsilon is 1e-7), gradient finite)."""
    from .. import physics

    def probe(what, y, y_hat=None):
        if what == "value":
            return physics.evaluate_loss(fn, y, y_hat)
        if what == "grad":
            return np.ravel(physics.evaluate_loss_gradient(fn, y, y_hat)).astype(float)
        if what == "zero":
            value = physics.evaluate_loss(fn, y, y)
            grad = physics.evaluate_loss_gradient(fn, y, y)
            return (bool(abs(value) < 2e-3), bool(np.all(np.isfinite(grad))))
        raise ValueError(f"unknown probe {what!r}")

    return probe


def _loss_cases() -> list:
    rng = np.random.default_rng(107)
    # multiples of 1/8: squares and their sums are exact in float32, so any order of summation gives the same norm
    y, y_hat = rng.integers(-24, 25, size=32) / 8.0, rng.integers(-24, 25, size=32) / 8.0
    y0 = np.array([[0.5], [1.0], [0.0]])
    away = y0 + np.array([[3.0], [0.0], [-4.0]])
    return [
        Case("loss/simple", "errors (0, 0, 2)", ("value", np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0, 5.0])),
             "the L2 norm of the batch error: sqrt(sum (y - y_hat)^2), here 2", kind="scalar", expected=2.0),
        Case("loss/not-mean", "errors (3, 4)", ("value", np.array([3.0, 4.0]), np.array([0.0, 0.0])),
             "sum the squared errors over the batch, then take the square root: 5", kind="scalar", expected=5.0),
        Case("loss/batch", "a batch of 32", ("value", y, y_hat), "sqrt of the plain sum of squared errors over the batch",
             kind="scalar", expected=float(np.sqrt(np.sum((y - y_hat) ** 2)))),
        Case("loss/columns", "(batch, 1) shapes", ("value", np.array([[1.0], [2.0]]), np.array([[0.0], [0.0]])),
             "one number for the batch: reduce over all entries (Keras passes (batch, 1) tensors), sqrt(5)",
             kind="scalar", expected=float(np.sqrt(5.0))),
        Case("loss/zero-error", "finite gradient at zero error", ("zero", y0),
             "sqrt has an infinite slope at 0, so at zero error the gradient is 0 * inf = NaN (one exactly fitted batch makes every "
             "weight NaN): put a tiny constant under the root, sqrt(sum (y - y_hat)^2 + 1e-12)", kind="bools", expected=(True, True)),
        Case("loss/gradient", "gradient (y_hat - y) / ||y_hat - y||", ("grad", y0, away),
             "away from 0 the gradient is the norm's, (y_hat - y) / ||y_hat - y||: keras.ops only, no stop_gradient, no numpy",
             expected=np.array([0.6, 0.0, -0.8])),
    ]


def _loss_fn(body):
    """A mistaken loss on flattened tensors: ``body(ops, e)`` with ``e = y_hat - y`` flat (TensorFlow imported on the first call)."""
    def loss(y, y_hat):
        from .. import physics

        keras, _ = physics._keras()
        ops = keras.ops
        return body(ops, ops.reshape(y_hat, (-1,)) - ops.reshape(y, (-1,)))

    return loss


def _stopped(y, y_hat):
    from .. import physics

    keras, _ = physics._keras()
    ops = keras.ops
    e = ops.reshape(ops.stop_gradient(y_hat), (-1,)) - ops.reshape(y, (-1,))
    return ops.sqrt(ops.sum(e * e) + 1e-12)


def _per_sample(y, y_hat):
    from .. import physics

    keras, _ = physics._keras()
    ops = keras.ops
    return ops.sqrt(ops.sum(ops.square(y - y_hat), axis=-1))


MEAN_SQUARE = Mistake("mean square", "you took the mean of the squared errors (Keras' MSE): the handout's loss is the L2 norm, "
                      "sqrt(sum (y - y_hat)^2), a sum and a square root", _loss_fn(lambda ops, e: ops.mean(e * e)))
ROOT_MEAN = Mistake("root mean square", "you took the mean instead of the sum under the root (RMS): the handout sums over the batch, "
                    "sqrt(sum (y - y_hat)^2)", _loss_fn(lambda ops, e: ops.sqrt(ops.mean(e * e))))
HALF = Mistake("l2_loss", "tf.nn.l2_loss is sum(t^2) / 2, half the squared norm: the handout's loss is sqrt(sum (y - y_hat)^2)",
               _loss_fn(lambda ops, e: ops.sum(e * e) / 2))
SQUARED = Mistake("squared norm", "you returned the squared norm, sum (y - y_hat)^2: take its square root",
                  _loss_fn(lambda ops, e: ops.sum(e * e)))
L1 = Mistake("L1", "you summed the absolute errors (the L1 norm): the handout's loss is the L2 norm, sqrt(sum (y - y_hat)^2)",
             _loss_fn(lambda ops, e: ops.sum(ops.abs(e))))
NO_EPSILON = Mistake("no epsilon", "at zero error your gradient is NaN: sqrt has an infinite slope at 0 (0 * inf = NaN, and one "
                     "exactly fitted batch makes every weight NaN); put a tiny constant under the root, sqrt(sum (y - y_hat)^2 + 1e-12)",
                     _loss_fn(lambda ops, e: ops.sqrt(ops.sum(e * e))))
PER_SAMPLE = Mistake("per sample", "on (batch, 1) tensors your loss returns one number per sample (a sum over the last axis only): "
                     "flatten first, or reduce over every axis, to get one number for the batch", _per_sample)
STOPPED = Mistake("no gradient", "no gradient reaches y_hat (stop_gradient, or a numpy step): the loss must be made of keras.ops "
                  "(or tf) operations on y_hat itself", _stopped)

LOSS_MISTAKES = (MEAN_SQUARE, ROOT_MEAN, HALF, SQUARED, L1, NO_EPSILON, PER_SAMPLE, STOPPED)


@_recorded
@diagnoses(*LOSS_MISTAKES)
def check_loss(fn) -> CheckResult:
    """Check ``fn(y, y_hat)`` -> the batch L2 error norm, with a finite gradient at zero error (lesson 05)."""
    return run_check("check_loss", _loss_probe(fn), _loss_cases())


# ---------------------------------------------------------------- exercise 3: the physics net
def _run(model, x):
    """``model`` called once on the small probe batch ``x`` in inference mode, outputs as numpy.

    A direct call, not ``model.predict``: predict builds a data pipeline and traces a function per
    model, which for three images costs far more than the work (the values are the same).
    """
    from .. import physics

    keras, _ = physics._keras()
    out = model({k: keras.ops.convert_to_tensor(v, dtype="float32") for k, v in x.items()}, training=False)
    return [np.asarray(keras.ops.convert_to_numpy(t)) for t in out] if isinstance(out, (list, tuple)) else np.asarray(keras.ops.convert_to_numpy(out))


def _probe_inputs(n: int = 3, angles_deg=(10.0, 20.0, 20.0, 10.0, 30.0)):
    rng = np.random.default_rng(1)
    angles = np.deg2rad(list(angles_deg)[:n]).reshape(-1, 1)
    return {"img": rng.integers(0, 255, (n, 64, 64, 3)).astype("uint8"), "th": angles.astype("float32")}


def _input_names(model) -> set:
    names = {str(getattr(t, "name", "")).split(":")[0] for t in model.inputs}
    if isinstance(getattr(model, "_inputs_struct", None), dict):
        names |= set(model._inputs_struct)
    return names


def _outputs(model, names, x):
    from .. import physics

    keras, _ = physics._keras()
    probe = keras.Model(model.inputs, [model.get_layer(n).output for n in names])
    out = _run(probe, x)
    return out if isinstance(out, list) else [out]


def _model_probe(build_fn):
    """What the model cases ask of ``build_fn()`` (built once): yes/no properties, never weight-dependent values.

    ``"names"``: (input img, input th, layers p_class, mu, a); ``"p_class"``: (32 outputs, non-negative,
    rows sum to 1); ``"mu"``: (a (32, 1) kernel, mu = p_class @ kernel + bias); ``"law"``: (one output
    per clip, the output is the layer a's g max(0, sin th - mu cos th) of the model's own mu and th);
    ``"theta"``: the output changes when only th does.
    """
    built = {}

    def model():
        if "m" not in built:
            built["m"] = build_fn()
        return built["m"]

    def probe(what):
        m = model()
        if what == "names":
            layers = {layer.name for layer in m.layers}
            inputs = _input_names(m)
            return ("img" in inputs, "th" in inputs, "p_class" in layers, "mu" in layers, "a" in layers)
        x = _probe_inputs()
        layers = {layer.name for layer in m.layers}
        if what == "p_class":
            if "p_class" not in layers:
                return (False, False, False)
            (p,) = _outputs(m, ["p_class"], x)
            return (p.shape == (3, 32), bool(np.all(p >= 0)), bool(p.ndim == 2 and np.allclose(p.sum(axis=1), 1.0, atol=1e-5)))
        if what == "mu":  # a bias is redundant, sum_i p_i (w_i + b) since sum_i p_i = 1: accepted
            if "mu" not in layers:
                return (False, False)
            weights = m.get_layer("mu").get_weights()
            shaped = bool(weights) and np.shape(weights[0]) == (32, 1)
            if not shaped or "p_class" not in layers:
                return (shaped, False)
            p, mu = _outputs(m, ["p_class", "mu"], x)
            bias = weights[1] if len(weights) > 1 else 0.0
            return (True, bool(np.shape(mu) == (3, 1) and np.allclose(mu, p @ weights[0] + bias, atol=1e-5)))
        if what == "law":  # steep angles: the right law is positive for any mu below 1.19, so its inputs' order shows
            x = _probe_inputs(angles_deg=(50.0, 60.0, 70.0))
            a = np.asarray(_run(m, x))
            if not {"mu", "a"} <= layers:
                return (a.shape == (3, 1), False)
            (mu,) = _outputs(m, ["mu"], x)
            w = _g_weight(m.get_layer("a"))
            g = float(np.ravel(np.asarray(w.numpy()))[0]) if w is not None else float("nan")
            th = x["th"].astype(float)
            want = g * np.maximum(0.0, np.sin(th) - np.asarray(mu, float).reshape(-1, 1) * np.cos(th))
            return (a.shape == (3, 1), bool(a.shape == (3, 1) and np.allclose(a, want, atol=1e-4, rtol=1e-4)))
        if what == "theta":  # the same images at -0.5 rad (the right law gives 0 for mu > -0.55) and at 1.5 rad (positive for mu < 14)
            low, high = (dict(x, th=np.full_like(x["th"], t)) for t in (-0.5, 1.5))
            a, b = np.asarray(_run(m, low)), np.asarray(_run(m, high))
            return bool(a.shape == b.shape and not np.allclose(a, b))
        raise ValueError(f"unknown probe {what!r}")

    return probe


def _model_cases() -> list:
    return [
        Case("model/layers", "layers img, th, p_class, mu, a", ("names",),
             "name the layers exactly: inputs 'img' and 'th' (Input(name=...)); layers 'p_class', 'mu' and 'a' (name=...)",
             kind="bools", expected=(True,) * 5),
        Case("model/p_class", "p_class is a softmax over 32", ("p_class",),
             "p_class: Dense(32, activation='softmax'), the material probabilities (non-negative, each row sums to 1)",
             kind="bools", expected=(True, True, True)),
        Case("model/mu", "mu = sum_i p_i mu_i", ("mu",),
             "mu: Dense(1) on p_class, no activation, so its 32 weights are the mu_i (use_bias=False is clean; a bias b is "
             "redundant, since the p_i sum to 1: it only shifts every mu_i by b)", kind="bools", expected=(True, True)),
        Case("model/law", "a = law layer on [mu, th]", ("law",),
             "the output is your law layer 'a' applied to [mu, th] in that order: g max(0, sin th - mu cos th), shape (batch, 1)",
             kind="bools", expected=(True, True)),
        Case("model/theta", "the output depends on th", ("theta",),
             "feed the input th itself to the law layer: the acceleration must change with the incline angle", kind="bool", expected=True),
    ]


def _tiny_model(p_activation="softmax", mu_activation=None, mu_on="p", law_inputs="mu-th", names=("img", "th", "p_class", "mu", "a")):
    """A mistaken physics net, built lazily (pooled pixels as the trunk, the course's law layer)."""
    def build():
        from .. import physics

        keras, _ = physics._keras()
        L = keras.layers
        img = keras.Input((64, 64, 3), name=names[0])
        th = keras.Input((1,), name=names[1])
        x = L.Flatten()(L.MaxPooling2D(8)(L.Rescaling(1 / 255)(img)))
        x = L.Dense(24, activation="relu")(x)
        p = L.Dense(32, activation=p_activation, name=names[2])(x)
        mu = L.Dense(1, use_bias=False, activation=mu_activation, name=names[3])(x if mu_on == "features" else p)
        if law_inputs == "th-mu":
            pair = [th, mu]
        elif law_inputs == "guess":  # the angle read off the image features, the input th left unused
            pair = [mu, L.Dense(1, name="theta_guess")(x)]
        else:
            pair = [mu, th]
        a = physics.AccelerationLaw(name=names[4])(pair)
        return keras.Model(inputs={"img": img, "th": th}, outputs=a)

    return build


P_RELU = Mistake("p_class relu", "p_class is not a softmax (its rows do not sum to 1): use Dense(32, activation='softmax'), "
                 "so that the p_i are the material probabilities of mu = sum_i p_i mu_i", _tiny_model(p_activation="relu"))
P_LINEAR = Mistake("p_class linear", "p_class has no activation (its outputs can be negative and do not sum to 1): use "
                   "Dense(32, activation='softmax')", _tiny_model(p_activation=None))
MU_ACTIVATION = Mistake("mu activation", "mu has an activation: mu must be the plain weighted sum sum_i p_i mu_i, Dense(1) with no "
                        "activation (an activation also bounds mu, a sigmoid to (0, 1))", _tiny_model(mu_activation="sigmoid"))
MU_ON_FEATURES = Mistake("mu on features", "mu is not computed from p_class (its kernel is not 32 x 1, and p_class, which then "
                         "leads nowhere, is not part of the model): mu = Dense(1)(p_class), so that its 32 weights are the per-class mu_i",
                         _tiny_model(mu_on="features"))
THETA_UNUSED = Mistake("theta not wired", "the input th does not reach the law layer (the output does not change with the angle): "
                       "apply the law to [mu, th], th the model's input", _tiny_model(law_inputs="guess"))
LAW_SWAPPED = Mistake("law inputs swapped", "you passed [th, mu] to the law layer: it reads mu, theta = inputs, so pass [mu, th]",
                      _tiny_model(law_inputs="th-mu"))
P_MISNAMED = Mistake("p_class misnamed", "the layer of class probabilities is not named 'p_class': name it (Dense(32, "
                     "activation='softmax', name='p_class')), the check and the lesson's tools find it by name",
                     _tiny_model(names=("img", "th", "probs", "mu", "a")))
MU_MISNAMED = Mistake("mu misnamed", "the friction layer is not named 'mu' (the homework's test.py reads mu_class: here it is "
                      "'mu'): Dense(1, use_bias=False, name='mu')", _tiny_model(names=("img", "th", "p_class", "mu_class", "a")))

MODEL_MISTAKES = (P_RELU, P_LINEAR, MU_ACTIVATION, MU_ON_FEATURES, THETA_UNUSED, LAW_SWAPPED, P_MISNAMED, MU_MISNAMED)


@_recorded
@diagnoses(*MODEL_MISTAKES)
def check_model(build_fn) -> CheckResult:
    """Check ``build_fn()`` -> the physics net's structure (lesson 05): names, the softmax, mu's weighted sum, the law's wiring."""
    return run_check("check_model", _model_probe(build_fn), _model_cases())
