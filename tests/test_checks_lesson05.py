"""Exercise checks of lesson 05: full marks for the reference, the intended hint for realistic mistakes."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks

# ---------------------------------------------------------------- lesson 05
from gradelib import physics

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


def _law_class(fn, trainable=True, use_init=True):
    keras, _ = physics._keras()

    class Law(keras.layers.Layer):
        def __init__(self, g_init=9.81, **kw):
            super().__init__(**kw)
            self.g_init = g_init

        def build(self, shape):
            init = self.g_init if use_init else 9.81
            self.g = self.add_weight(name="g", shape=(), initializer=keras.initializers.Constant(init), trainable=trainable)

        def call(self, inputs):
            mu, th = inputs
            return fn(keras.ops, self.g, mu, th)

    return Law


def test_lesson_05_references_score_full_marks():
    for check, ref in [(checks.check_acceleration_law, physics.AccelerationLaw), (checks.check_loss, physics.loss),
                       (checks.check_model, physics.build_model)]:
        result = check(ref)
        assert result.score == result.total >= 4, repr(result)
    assert checks.check_acceleration_law(physics.AccelerationLaw).total == 5 and checks.check_loss(physics.loss).total == 5


def test_law_mistakes():
    degrees = _law_class(lambda ops, g, mu, th: g * (ops.sin(th * 180 / np.pi) - mu * ops.cos(th * 180 / np.pi)))
    assert failed_with(checks.check_acceleration_law(degrees), "theta = 20 deg, mu = 0.2", "radians")
    plus = _law_class(lambda ops, g, mu, th: g * (ops.sin(th) + mu * ops.cos(th)))
    assert failed_with(checks.check_acceleration_law(plus), "theta = 20 deg, mu = 0.2", "sin theta - mu cos theta")
    frozen = _law_class(lambda ops, g, mu, th: g * (ops.sin(th) - mu * ops.cos(th)), trainable=False)
    assert failed_with(checks.check_acceleration_law(frozen), "g is a trainable weight", "add_weight")
    fixed = _law_class(lambda ops, g, mu, th: g * (ops.sin(th) - mu * ops.cos(th)), use_init=False)
    assert failed_with(checks.check_acceleration_law(fixed), "g starts at g_init", "g_init")
    unclamped = _law_class(lambda ops, g, mu, th: g * (ops.sin(th) - mu * ops.cos(th)))  # the homework's formula
    result = checks.check_acceleration_law(unclamped)
    assert failed_with(result, "held: theta = 10 deg, mu = 0.3 (a = 0)", "max(0, sin theta - mu cos theta)") and result.score == result.total - 1


def test_law_check_accepts_every_clamp():
    for clamp in (lambda ops, x: ops.relu(x), lambda ops, x: ops.maximum(x, 0.0), lambda ops, x: ops.where(x > 0, x, 0.0)):
        law = _law_class(lambda ops, g, mu, th, c=clamp: c(ops, g * (ops.sin(th) - mu * ops.cos(th))))
        result = checks.check_acceleration_law(law)
        assert result.score == result.total == 5, repr(result)


def test_loss_mistakes():
    keras, tf = physics._keras()
    ops = keras.ops
    mean_sq = lambda y, yh: ops.mean(ops.square(ops.reshape(y, (-1,)) - ops.reshape(yh, (-1,))))  # noqa: E731
    assert failed_with(checks.check_loss(mean_sq), "errors (0, 0, 2)", "sqrt(sum (y - y_hat)^2)")
    rms = lambda y, yh: ops.sqrt(ops.mean(ops.square(ops.reshape(y, (-1,)) - ops.reshape(yh, (-1,)))))  # noqa: E731
    assert failed_with(checks.check_loss(rms), "errors (3, 4)", "mean instead of norm")
    half = lambda y, yh: tf.nn.l2_loss(ops.reshape(y, (-1,)) - ops.reshape(yh, (-1,)))  # noqa: E731
    assert failed_with(checks.check_loss(half), "a batch of 32", "tf.nn.l2_loss")
    per_sample = lambda y, yh: ops.sqrt(ops.sum(ops.square(y - yh), axis=-1))  # noqa: E731
    assert failed_with(checks.check_loss(per_sample), "(batch, 1) shapes", "flatten")
    plain = lambda y, yh: ops.sqrt(ops.sum(ops.square(ops.reshape(y, (-1,)) - ops.reshape(yh, (-1,)))))  # noqa: E731
    result = checks.check_loss(plain)  # right values, NaN gradient at zero error
    assert failed_with(result, "finite gradient at zero error", "tiny constant under the root") and result.score == result.total - 1
    norm = lambda y, yh: tf.norm(tf.reshape(y - yh, [-1]))  # noqa: E731  (the same hole)
    assert failed_with(checks.check_loss(norm), "finite gradient at zero error", "0 * inf = NaN")
    stopped = lambda y, yh: ops.sqrt(ops.sum(ops.square(ops.reshape(y, (-1,)) - ops.reshape(ops.stop_gradient(yh), (-1,)))) + 1e-12)  # noqa: E731
    assert failed_with(checks.check_loss(stopped), "finite gradient at zero error", "no stop_gradient")


def test_loss_check_accepts_every_correct_loss():
    keras, tf = physics._keras()
    ops = keras.ops

    def flat(y, yh):
        return ops.reshape(y, (-1,)) - ops.reshape(yh, (-1,))

    def double_where(y, yh):
        s = ops.sum(ops.square(flat(y, yh)))
        return ops.where(s > 0, ops.sqrt(ops.where(s > 0, s, 1.0)), 0.0)

    correct = [
        lambda y, yh: ops.sqrt(ops.sum(ops.square(flat(y, yh))) + 1e-12),
        lambda y, yh: ops.sqrt(ops.sum(ops.square(flat(y, yh))) + keras.config.epsilon()),
        lambda y, yh: ops.sqrt(ops.maximum(ops.sum(ops.square(flat(y, yh))), 1e-12)),
        double_where,
        lambda y, yh: tf.sqrt(tf.reduce_sum(tf.square(y - yh)) + 1e-10),
    ]
    for fn in correct:
        result = checks.check_loss(fn)
        assert result.score == result.total == 5, repr(result)


def tiny_model(p_head=None, mu_layer=None, mu_on_features=False, names=("p_class", "a")):
    """The smallest model of problem 3: pooled pixels -> ``p_head`` -> ``mu_layer`` -> the law on [mu, th].

    Defaults: ``Dense(32, softmax)`` named 'p_class', ``Dense(1, use_bias=False)`` named 'mu'.
    """
    keras, _ = physics._keras()
    L = keras.layers
    img = keras.Input((64, 64, 3), name="img")
    th = keras.Input((1,), name="th")
    x = L.Flatten()(L.MaxPooling2D(8)(L.Rescaling(1 / 255)(img)))
    p = (p_head or L.Dense(32, activation="softmax", name=names[0]))(x)
    mu = (mu_layer or L.Dense(1, use_bias=False, name="mu"))(x if mu_on_features else p)
    return keras.Model(inputs={"img": img, "th": th}, outputs=physics.AccelerationLaw(name=names[1])([mu, th]))


def test_model_mistakes():
    keras, _ = physics._keras()
    L = keras.layers
    assert failed_with(checks.check_model(lambda: tiny_model(names=("probs", "a"))), "layers img, th, p_class, mu, a", "name the layers")
    relu = lambda: tiny_model(p_head=L.Dense(32, activation="relu", name="p_class"))  # noqa: E731
    assert failed_with(checks.check_model(relu), "p_class is a softmax over 32", "softmax")
    with_bias = lambda: tiny_model(mu_layer=L.Dense(1, use_bias=True, name="mu"))  # noqa: E731
    assert checks.check_model(with_bias).score == 4  # a bias is redundant under the softmax: accepted

    def mu_from(source, activation=None):
        return tiny_model(mu_layer=L.Dense(1, activation=activation, name="mu"), mu_on_features=source == "features")

    assert failed_with(checks.check_model(lambda: mu_from("p", "sigmoid")), "mu = sum_i p_i mu_i", "no activation")


def test_model_check_accepts_a_bias_on_mu():
    """sum_i p_i w_i + b = sum_i p_i (w_i + b) because sum_i p_i = 1: the bias only shifts every mu_i."""
    keras, _ = physics._keras()
    model = tiny_model(mu_layer=keras.layers.Dense(1, use_bias=True, name="mu", bias_initializer=keras.initializers.Constant(0.07)))
    assert model.get_layer("mu").get_weights()[1][0] == pytest.approx(0.07)
    result = checks.check_model(lambda: model)
    assert result.score == result.total == 4, repr(result)
    # the identity the acceptance rests on, numerically
    w, b = model.get_layer("mu").get_weights()
    probs = np.random.default_rng(0).dirichlet(np.ones(32), size=5)
    np.testing.assert_allclose(probs @ w + b, probs @ (w + b), rtol=1e-6)




def test_stub_layer_is_not_attempted():
    keras, _ = physics._keras()

    class Stub(keras.layers.Layer):
        def __init__(self, g_init=9.81, **kw):
            super().__init__(**kw)

        def build(self, shape):
            raise NotImplementedError()

        def call(self, inputs):
            raise NotImplementedError()

    result = checks.check_acceleration_law(Stub)
    assert result.score == 0 and not result.attempted and all(status == "not attempted" for _, status, _ in result.rows)




def test_model_check_accepts_a_separate_softmax_layer():
    keras, _ = physics._keras()
    L = keras.layers
    model = tiny_model(p_head=lambda x: L.Softmax(name="p_class")(L.Dense(32)(x)))
    assert checks.check_model(lambda: model).score == 4


# ---------------------------------------------------------------- problem 3 written the starter's way
# The homework's model.py starter: ``AccelerationLaw(**kwargs)`` (no g_init), ``g`` a (1,) weight
# starting at 16 (pixels/frame^2), ``mu, th = inputs``; ``build_model()`` with ``Input(name='img')``,
# ``Input(name='th')``, ``Dense(32, softmax, name='p_class')``, ``Dense(1, name='mu')`` (default
# bias), ``AccelerationLaw(name='a')((mu, th))`` and ``Model(inputs=[img_input, th], outputs=a)``.
def _starter_law(formula):
    keras, tf = physics._keras()

    class AccelerationLaw(tf.keras.layers.Layer):
        def __init__(self, **kwargs):
            super().__init__(**kwargs)

        def build(self, input_shape):
            self.g = self.add_weight(name="g", shape=(1,), initializer=tf.keras.initializers.Constant(16), trainable=True)

        def call(self, inputs):
            mu, th = inputs
            return formula(tf, self.g, mu, th)

    return AccelerationLaw


STARTER_LAWS = {
    "tf.maximum": lambda tf, g, mu, th: g * tf.maximum(tf.sin(th) - mu * tf.cos(th), 0.0),
    "tf.nn.relu": lambda tf, g, mu, th: tf.nn.relu(g * (tf.sin(th) - mu * tf.cos(th))),
    "clip": lambda tf, g, mu, th: g * tf.clip_by_value(tf.math.sin(th) - mu * tf.math.cos(th), 0.0, 1e9),
}


@pytest.mark.parametrize("name", sorted(STARTER_LAWS))
def test_starter_style_law_scores_full_marks(name):
    law = _starter_law(STARTER_LAWS[name])
    assert law().built is False and "g_init" not in law.__init__.__code__.co_varnames  # the starter's form
    result = checks.check_acceleration_law(law)
    assert result.score == result.total == 5, repr(result)


def test_starter_style_law_mutants_fail_with_their_hint():
    unclamped = checks.check_acceleration_law(_starter_law(lambda tf, g, mu, th: g * (tf.sin(th) - mu * tf.cos(th))))
    assert failed_with(unclamped, "held: theta = 10 deg, mu = 0.3 (a = 0)", "max(0, sin theta - mu cos theta)")
    assert unclamped.score == unclamped.total - 1
    constant = checks.check_acceleration_law(_starter_law(lambda tf, g, mu, th: 16.0 * tf.maximum(tf.sin(th) - mu * tf.cos(th), 0.0)))
    assert failed_with(constant, "g starts at g_init", "not a constant such as 16") and constant.score <= 1
    degrees = checks.check_acceleration_law(
        _starter_law(lambda tf, g, mu, th: g * tf.maximum(tf.sin(th * 180 / np.pi) - mu * tf.cos(th * 180 / np.pi), 0.0)))
    assert failed_with(degrees, "theta = 20 deg, mu = 0.2", "radians")
    keras, tf = physics._keras()

    class NoWeight(tf.keras.layers.Layer):  # g a plain number: nothing to learn
        def call(self, inputs):
            mu, th = inputs
            return 16.0 * tf.maximum(tf.sin(th) - mu * tf.cos(th), 0.0)

    result = checks.check_acceleration_law(NoWeight)
    assert result.score == 0 and any("no weight named 'g'" in hint for _, _, hint in result.rows)


def test_starter_style_loss_scores_full_marks():
    _, tf = physics._keras()

    def loss(y, y_hat):  # the starter's signature, tf ops, a tiny constant under the root
        return tf.sqrt(tf.reduce_sum(tf.square(tf.reshape(y, [-1]) - tf.reshape(y_hat, [-1]))) + 1e-12)

    def loss_norm(y, y_hat):
        d = tf.reshape(y - y_hat, [-1])
        return tf.sqrt(tf.tensordot(d, d, 1) + 1e-9)

    for fn in (loss, loss_norm):
        result = checks.check_loss(fn)
        assert result.score == result.total == 5, repr(result)


def _starter_model(mu_bias=True, law=None):
    keras, tf = physics._keras()
    law = law or _starter_law(STARTER_LAWS["tf.maximum"])
    img_input = tf.keras.Input(shape=(64, 64, 3), name="img")
    th = tf.keras.Input(shape=(1,), name="th")
    x = tf.keras.layers.Rescaling(1 / 255)(img_input)
    x = tf.keras.layers.Conv2D(8, 5, strides=4, activation="relu")(x)
    x = tf.keras.layers.Flatten()(x)
    p_class = tf.keras.layers.Dense(32, activation="softmax", name="p_class")(x)
    mu = tf.keras.layers.Dense(1, name="mu", use_bias=mu_bias)(p_class)
    a = law(name="a")((mu, th))
    return tf.keras.Model(inputs=[img_input, th], outputs=a)


def test_starter_style_model_scores_full_marks():
    for bias in (True, False):
        result = checks.check_model(lambda b=bias: _starter_model(mu_bias=b))
        assert result.score == result.total == 4, repr(result)


def test_starter_style_model_mutant_fails():
    keras, tf = physics._keras()

    def relu_classes():
        img_input = tf.keras.Input(shape=(64, 64, 3), name="img")
        th = tf.keras.Input(shape=(1,), name="th")
        p_class = tf.keras.layers.Dense(32, activation="relu", name="p_class")(tf.keras.layers.Flatten()(img_input))
        mu = tf.keras.layers.Dense(1, name="mu")(p_class)
        return tf.keras.Model(inputs=[img_input, th], outputs=_starter_law(STARTER_LAWS["tf.maximum"])(name="a")((mu, th)))

    result = checks.check_model(relu_classes)
    assert failed_with(result, "p_class is a softmax over 32", "softmax") and result.score < result.total
