"""Exercise checks of lesson 05: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, forbids, run_check

forbids("check_acceleration_law", "gradelib.physics.AccelerationLaw")
forbids("check_loss", "gradelib.physics.loss")
forbids("check_model", "gradelib.physics.build_model", "gradelib.physics.build_baseline_model", "gradelib.physics.build_object_model")

def _takes_g_init(layer_cls) -> bool:
    """Whether the layer's constructor names a ``g_init`` argument (the lesson's form)."""
    import inspect

    try:
        params = inspect.signature(layer_cls.__init__).parameters
    except (TypeError, ValueError):
        return False
    return "g_init" in params


def _g_weight(layer):
    """The layer's weight ``g``: the one named ``g``, else its only weight (None if neither)."""
    weights = list(layer.weights)
    named = [w for w in weights if str(w.name).split("/")[-1].split(":")[0] == "g"]
    return named[0] if len(named) == 1 else (weights[0] if len(weights) == 1 else None)


def _law_layer(layer_cls, g: float, mu, th):
    """A built instance of ``layer_cls`` whose ``g`` is ``g``.

    With a ``g_init`` argument (the lesson's form) the layer is constructed with ``g_init=g``;
    without one (the homework's starter, ``AccelerationLaw(**kwargs)`` with ``g`` starting at 16)
    it is constructed bare, built on ``[mu, th]``, and ``g`` is set through its weight.
    """
    from .. import physics

    if _takes_g_init(layer_cls):
        return layer_cls(g_init=g)
    layer = layer_cls()
    physics.evaluate_layer(layer, mu, th)  # builds it
    w = _g_weight(layer)
    if w is None:
        raise ValueError("the layer has no g_init argument and no weight named 'g' to set: "
                         "create g in build() with self.add_weight(name='g', ...)")
    w.assign(np.full(tuple(w.shape), g, dtype="float32"))
    return layer


def _law_cases() -> list:
    from .. import physics

    th20 = np.deg2rad(20.0)
    mus = np.array([[0.0], [0.2], [0.35]], dtype="float32")
    ths = np.full((3, 1), th20, dtype="float32")

    def law_value(expected, mu, th, g=9.81):
        def judge(layer_cls):
            out = physics.evaluate_layer(_law_layer(layer_cls, g, mu, th), mu, th)
            return bool(np.allclose(np.ravel(out), expected, atol=1e-4))

        return judge

    def g_trainable(layer_cls):
        layer = _law_layer(layer_cls, 9.81, mus, ths)
        physics.evaluate_layer(layer, mus, ths)
        return "g" in physics.trainable_weight_names(layer)

    def g_learned_scale(layer_cls):  # g_init honoured, or (no g_init) the output scales with the weight g
        layer = _law_layer(layer_cls, 2.0, [[0.1]], [[th20]])
        out = physics.evaluate_layer(layer, [[0.1]], [[th20]])
        return bool(np.allclose(np.ravel(out), 2.0 * (np.sin(th20) - 0.1 * np.cos(th20)), atol=1e-5))

    th10 = np.deg2rad(10.0)
    held = 9.81 * np.maximum(0.0, np.sin(th10) - np.array([0.3, 0.1]) * np.cos(th10))  # (0, 0.7392...)
    return [
        Case("law/20deg", "theta = 20 deg, mu = 0.2", (), "a = g (sin theta - mu cos theta) with theta in radians: 1.5115 m/s^2",
             judge=law_value([1.5115405], [[0.2]], [[th20]])),
        Case("law/held", "held: theta = 10 deg, mu = 0.3 (a = 0)", (),
             "static friction holds an object with mu >= tan theta: it does not move, a = 0, not negative; "
             "clamp: g max(0, sin theta - mu cos theta) (keras.ops.relu or keras.ops.maximum)",
             judge=law_value(held, [[0.3], [0.1]], [[th10], [th10]])),
        Case("law/batch", "a batch of three", (), "the layer must work on (batch, 1) tensors: use keras.ops.sin / keras.ops.cos",
             judge=law_value(9.81 * np.maximum(0, np.sin(th20) - mus.ravel() * np.cos(th20)), mus, ths)),
        Case("law/g-weight", "g is a trainable weight", (), "create g in build() with self.add_weight(name='g', trainable=True)",
             judge=g_trainable),
        Case("law/g-init", "g starts at g_init", (),
             "initialise g from the g_init argument (the real labels are in pixels/frame^2); without a g_init argument, "
             "multiply by the weight self.g itself, not a constant such as 16 or 9.81",
             judge=g_learned_scale),
    ]


def check_acceleration_law(layer_class) -> CheckResult:
    """Check a Keras layer class computing the ramp law (lesson 05).

    The layer takes ``[mu, theta]`` and returns ``g max(0, sin theta - mu cos theta)``: the case
    "held" has ``mu > tan theta`` (label 0), so the homework's unclamped formula fails it (and
    only it); ``keras.ops.relu`` and ``keras.ops.maximum(0, .)`` both pass. The layer may take a
    ``g_init`` argument (the lesson's ``layer_class(g_init=...)``) or none (the homework's starter
    ``AccelerationLaw(**kwargs)``, ``g`` starting at 16): then ``g`` is set through the layer's
    weight named ``g`` (or its only weight), of any shape (``()`` or the starter's ``(1,)``).
    """
    cases = _law_cases()
    return run_check("check_acceleration_law", lambda: layer_class, cases)


def _loss_cases() -> list:
    from .. import physics

    rng = np.random.default_rng(107)
    y, y_hat = rng.normal(size=32).round(3), rng.normal(size=32).round(3)

    def value(yy, yh, expected):  # atol: a tiny constant under the root (for the gradient at 0) is correct
        return lambda fn: bool(np.isclose(physics.evaluate_loss(fn, yy, yh), expected, rtol=1e-4, atol=1e-4))

    def finite_gradient_at_zero(fn):
        yy = np.array([[0.5], [1.0], [0.0]])
        value_ok = abs(physics.evaluate_loss(fn, yy, yy)) < 1e-3  # sqrt(eps) for eps up to 1e-6 (Keras' epsilon is 1e-7)
        grad = physics.evaluate_loss_gradient(fn, yy, yy)
        # and away from 0 the gradient is the norm's: (y_hat - y) / ||y_hat - y|| (the closed form)
        yh = yy + np.array([[3.0], [0.0], [-4.0]])
        grad_away = physics.evaluate_loss_gradient(fn, yy, yh)
        return bool(value_ok and np.all(np.isfinite(grad)) and np.allclose(grad_away, (yh - yy) / 5.0, atol=1e-4))

    return [
        Case("loss/simple", "errors (0, 0, 2)", (), "the L2 norm: sqrt(sum (y - y_hat)^2), here 2",
             judge=value([1.0, 2.0, 3.0], [1.0, 2.0, 5.0], 2.0)),
        Case("loss/not-mean", "errors (3, 4)", (), "mean instead of norm? the handout sums over the batch, then takes the square root: 5",
             judge=value([3.0, 4.0], [0.0, 0.0], 5.0)),
        Case("loss/not-half", "a batch of 32", (), "tf.nn.l2_loss is sum(t^2) / 2, not the norm: take sqrt of the plain sum",
             judge=value(y, y_hat, float(np.sqrt(np.sum((y - y_hat) ** 2))))),
        Case("loss/columns", "(batch, 1) shapes", (), "flatten or reduce over all entries: Keras passes (batch, 1) tensors",
             judge=value(np.array([[1.0], [2.0]]), np.array([[0.0], [0.0]]), float(np.sqrt(5.0)))),
        Case("loss/zero-error", "finite gradient at zero error", (),
             "sqrt has an infinite slope at 0, so at zero error the gradient is 0 * inf = NaN (one exactly fitted batch makes every weight NaN): "
             "put a tiny constant under the root, sqrt(sum (y - y_hat)^2 + 1e-12); away from 0 the gradient must be the norm's, "
             "(y_hat - y) / ||y_hat - y|| (keras.ops only, no stop_gradient)",
             judge=finite_gradient_at_zero),
    ]


def check_loss(fn) -> CheckResult:
    """Check ``fn(y, y_hat)`` -> the batch L2 error norm (lesson 05)."""
    return run_check("check_loss", lambda: fn, _loss_cases())


def _run(model, x):
    """``model`` called once on the small probe batch ``x`` in inference mode, outputs as numpy.

    A direct call, not ``model.predict``: predict builds a data pipeline and traces a function per
    model, which for three images costs far more than the work (the values are the same).
    """
    from .. import physics

    keras, _ = physics._keras()
    out = model({k: keras.ops.convert_to_tensor(v, dtype="float32") for k, v in x.items()}, training=False)
    return [np.asarray(keras.ops.convert_to_numpy(t)) for t in out] if isinstance(out, (list, tuple)) else np.asarray(keras.ops.convert_to_numpy(out))


def _probe_inputs(n: int = 3):
    rng = np.random.default_rng(1)
    angles = np.deg2rad([10.0, 20.0, 20.0, 10.0, 30.0][:n]).reshape(-1, 1)
    return {"img": rng.integers(0, 255, (n, 64, 64, 3)).astype("uint8"), "th": angles.astype("float32")}


def _model_cases() -> list:
    def has_layers(model):
        names = {layer.name for layer in model.layers}
        return {"p_class", "mu", "a"} <= names and {"img", "th"} <= set(model.input_names if hasattr(model, "input_names") else names)

    def softmax_classes(model):  # any layer named p_class whose 32 outputs are probabilities
        from .. import physics

        rng = np.random.default_rng(1)
        x = {"img": rng.integers(0, 255, (3, 64, 64, 3)).astype("uint8"), "th": np.deg2rad([[10.0], [20.0], [20.0]]).astype("float32")}
        keras, _ = physics._keras()
        probe = keras.Model(model.inputs, model.get_layer("p_class").output)
        p = _run(probe, x)
        return p.shape == (3, 32) and bool(np.all(p >= 0)) and bool(np.allclose(p.sum(axis=1), 1.0, atol=1e-5))

    def mu_is_weighted_sum(model):  # mu = p @ w (+ b): a bias is redundant, sum_i p_i (w_i + b) since sum_i p_i = 1
        from .. import physics

        layer = model.get_layer("mu")
        weights = layer.get_weights()
        if not weights or np.shape(weights[0]) != (32, 1):
            return False
        keras, _ = physics._keras()
        probe = keras.Model(model.inputs, [model.get_layer("p_class").output, layer.output])
        p, mu = _run(probe, _probe_inputs())
        bias = weights[1] if len(weights) > 1 else 0.0
        return mu.shape == (3, 1) and bool(np.allclose(mu, p @ weights[0] + bias, atol=1e-5))

    def output_shape(model):
        from .. import physics

        rng = np.random.default_rng(0)
        x = {"img": rng.integers(0, 255, (2, 64, 64, 3)).astype("uint8"), "th": np.deg2rad([[10.0], [20.0]]).astype("float32")}
        keras, _ = physics._keras()
        out = _run(model, x)
        return np.shape(out) == (2, 1)

    return [
        Case("model/layers", "layers img, th, p_class, mu, a", (), "name the layers exactly: inputs 'img' and 'th'; 'p_class', 'mu', 'a'",
             judge=has_layers),
        Case("model/p_class", "p_class is a softmax over 32", (), "p_class: Dense(32, activation='softmax'), the material probabilities",
             judge=softmax_classes),
        Case("model/mu", "mu = sum_i p_i mu_i", (),
             "mu: Dense(1) on p_class, no activation, so its 32 weights are the mu_i (use_bias=False is clean; a bias b is "
             "redundant, since the p_i sum to 1: it only shifts every mu_i by b)",
             judge=mu_is_weighted_sum),
        Case("model/output", "one acceleration per image", (), "the output is the law layer 'a' applied to [mu, th]: shape (batch, 1)",
             judge=output_shape),
    ]


def check_model(build_fn) -> CheckResult:
    """Check ``build_fn()`` -> the physics net's structure (lesson 05)."""
    built = {}

    def model():
        if "m" not in built:
            built["m"] = build_fn()
        return built["m"]

    return run_check("check_model", model, _model_cases())
