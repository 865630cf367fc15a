"""Exercise checks of lesson 05: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, run_check

def _law_cases() -> list:
    from .. import physics

    th20 = np.deg2rad(20.0)
    mus = np.array([[0.0], [0.2], [0.35]], dtype="float32")
    ths = np.full((3, 1), th20, dtype="float32")

    def law_value(expected, mu, th, g=9.81):
        def judge(layer_cls):
            out = physics.evaluate_layer(layer_cls(g_init=g), mu, th)
            return bool(np.allclose(np.ravel(out), expected, atol=1e-4))

        return judge

    def g_trainable(layer_cls):
        layer = layer_cls(g_init=9.81)
        physics.evaluate_layer(layer, mus, ths)
        return "g" in physics.trainable_weight_names(layer)

    def g_learned_scale(layer_cls):
        out = physics.evaluate_layer(layer_cls(g_init=2.0), [[0.1]], [[th20]])
        return bool(np.allclose(np.ravel(out), 2.0 * (np.sin(th20) - 0.1 * np.cos(th20)), atol=1e-5))

    return [
        Case("law/20deg", "theta = 20 deg, mu = 0.2", (), "a = g (sin theta - mu cos theta) with theta in radians: 1.5115 m/s^2",
             judge=law_value([1.5115405], [[0.2]], [[th20]])),
        Case("law/batch", "a batch of three", (), "the layer must work on (batch, 1) tensors: use keras.ops.sin / keras.ops.cos",
             judge=law_value(9.81 * np.maximum(0, np.sin(th20) - mus.ravel() * np.cos(th20)), mus, ths)),
        Case("law/g-weight", "g is a trainable weight", (), "create g in build() with self.add_weight(name='g', trainable=True)",
             judge=g_trainable),
        Case("law/g-init", "g starts at g_init", (), "initialise g from the g_init argument (the real labels are in pixels/frame^2)",
             judge=g_learned_scale),
    ]


def check_acceleration_law(layer_class) -> CheckResult:
    """Check a Keras layer class ``layer_class(g_init=...)`` computing the ramp law (lesson 05).

    The layer takes ``[mu, theta]`` and returns ``g (sin theta - mu cos theta)``; every case has
    ``mu < tan theta``, so the homework's law and the static-friction clip both pass.
    """
    cases = _law_cases()
    return run_check("check_acceleration_law", lambda: layer_class, cases)


def _loss_cases() -> list:
    from .. import physics

    rng = np.random.default_rng(107)
    y, y_hat = rng.normal(size=32).round(3), rng.normal(size=32).round(3)

    def value(yy, yh, expected):
        return lambda fn: bool(np.isclose(physics.evaluate_loss(fn, yy, yh), expected, rtol=1e-4))

    return [
        Case("loss/simple", "errors (0, 0, 2)", (), "the L2 norm: sqrt(sum (y - y_hat)^2), here 2",
             judge=value([1.0, 2.0, 3.0], [1.0, 2.0, 5.0], 2.0)),
        Case("loss/not-mean", "errors (3, 4)", (), "mean instead of norm? the handout sums over the batch, then takes the square root: 5",
             judge=value([3.0, 4.0], [0.0, 0.0], 5.0)),
        Case("loss/not-half", "a batch of 32", (), "tf.nn.l2_loss is sum(t^2) / 2, not the norm: take sqrt of the plain sum",
             judge=value(y, y_hat, float(np.sqrt(np.sum((y - y_hat) ** 2))))),
        Case("loss/columns", "(batch, 1) shapes", (), "flatten or reduce over all entries: Keras passes (batch, 1) tensors",
             judge=value(np.array([[1.0], [2.0]]), np.array([[0.0], [0.0]]), float(np.sqrt(5.0)))),
    ]


def check_loss(fn) -> CheckResult:
    """Check ``fn(y, y_hat)`` -> the batch L2 error norm (lesson 05)."""
    return run_check("check_loss", lambda: fn, _loss_cases())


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
        p = np.asarray(probe.predict(x, verbose=0))
        return p.shape == (3, 32) and bool(np.all(p >= 0)) and bool(np.allclose(p.sum(axis=1), 1.0, atol=1e-5))

    def mu_is_weighted_sum(model):
        layer = model.get_layer("mu")
        cfg = layer.get_config()
        return cfg.get("units") == 1 and not cfg.get("use_bias", True) and layer.get_weights()[0].shape == (32, 1)

    def output_shape(model):
        from .. import physics

        rng = np.random.default_rng(0)
        x = {"img": rng.integers(0, 255, (2, 64, 64, 3)).astype("uint8"), "th": np.deg2rad([[10.0], [20.0]]).astype("float32")}
        keras, _ = physics._keras()
        out = model.predict(x, verbose=0)
        return np.shape(out) == (2, 1)

    return [
        Case("model/layers", "layers img, th, p_class, mu, a", (), "name the layers exactly: inputs 'img' and 'th'; 'p_class', 'mu', 'a'",
             judge=has_layers),
        Case("model/p_class", "p_class is a softmax over 32", (), "p_class: Dense(32, activation='softmax'), the material probabilities",
             judge=softmax_classes),
        Case("model/mu", "mu = sum_i p_i mu_i", (), "mu: Dense(1, use_bias=False) on p_class, so its 32 weights are the mu_i",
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
