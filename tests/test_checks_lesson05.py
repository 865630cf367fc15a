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
    for check, ref, total in [(checks.check_acceleration_law, physics.AccelerationLaw, 9), (checks.check_loss, physics.loss, 9),
                              (checks.check_model, physics.build_model, 5)]:
        result = check(ref)
        assert result.score == result.total == total and not result.diagnosis, repr(result)


# ---------------------------------------------------------------- the catalogue: every mistake fails, with its own diagnosis
def _frozen(ops, g, mu, th):
    return ops.relu(g * (ops.sin(th) - mu * ops.cos(th)))


STUDENT_LAWS = {  # the catalogued mistakes as a student writes them (the lesson's form, g_init argument)
    "degrees": _law_class(lambda ops, g, mu, th: ops.maximum(g * (ops.sin(np.deg2rad(1.0) * th) - mu * ops.cos(np.deg2rad(1.0) * th)), 0.0)),
    "to degrees": _law_class(lambda ops, g, mu, th: ops.relu(g * (ops.sin(th * 180 / np.pi) - mu * ops.cos(th * 180 / np.pi)))),
    "no clamp": _law_class(lambda ops, g, mu, th: g * ops.sin(th) - g * mu * ops.cos(th)),
    "abs": _law_class(lambda ops, g, mu, th: g * ops.abs(ops.sin(th) - mu * ops.cos(th))),
    "friction adds": _law_class(lambda ops, g, mu, th: ops.maximum(g * (ops.sin(th) + mu * ops.cos(th)), 0.0)),
    "sign flipped": _law_class(lambda ops, g, mu, th: ops.relu(g * (mu * ops.cos(th) - ops.sin(th)))),
    "sin and cos swapped": _law_class(lambda ops, g, mu, th: ops.relu(g * (ops.cos(th) - mu * ops.sin(th)))),
    "g not trainable": _law_class(_frozen, trainable=False),
    "g_init ignored": _law_class(_frozen, use_init=False),
    "constant g": _law_class(lambda ops, g, mu, th: 9.81 * ops.relu(ops.sin(th) - mu * ops.cos(th))),
}


def _plain_number_law():
    keras, _ = physics._keras()

    class Law(keras.layers.Layer):
        def __init__(self, g_init=9.81, **kw):
            super().__init__(**kw)
            self.g = g_init  # a number, not a weight

        def call(self, inputs):
            mu, th = inputs
            return keras.ops.relu(self.g * (keras.ops.sin(th) - mu * keras.ops.cos(th)))

    return Law


@pytest.mark.parametrize("mistake", checks.lesson05.LAW_MISTAKES, ids=lambda m: m.name)
def test_each_law_mistake_fails_with_its_own_diagnosis(mistake):
    versions = [mistake.impl]
    if mistake.name in STUDENT_LAWS:
        versions.append(STUDENT_LAWS[mistake.name])
    if mistake.name == "g a number":
        versions.append(_plain_number_law())
    if mistake.name == "constant 16":
        versions.append(_starter_law(lambda tf, g, mu, th: 16.0 * tf.maximum(tf.sin(th) - mu * tf.cos(th), 0.0)))
    if mistake.name == "no clamp":
        versions.append(_starter_law(lambda tf, g, mu, th: g * (tf.sin(th) - mu * tf.cos(th))))  # the homework's formula
    if mistake.name == "degrees":
        versions.append(_starter_law(lambda tf, g, mu, th: g * tf.maximum(tf.sin(th * np.pi / 180) - mu * tf.cos(th * np.pi / 180), 0.0)))
    for law in versions:
        result = checks.check_acceleration_law(law)
        assert result.score < result.total and result.diagnosis == mistake.message, (mistake.name, repr(result))
        assert repr(result).count(mistake.message) == 1


def test_the_law_with_degrees_gets_one_hint():
    """Issue 26: degrees for radians printed one right hint and three about the clamp and g_init; now one diagnosis."""
    result = checks.check_acceleration_law(STUDENT_LAWS["to degrees"])
    text = repr(result)
    assert result.diagnosis == checks.lesson05.TO_DEGREES.message and "radians" in result.diagnosis
    assert "Hint" not in text and "clamp" not in text
    assert text.count("(see the diagnosis above)") == result.total - result.score == 8  # every case but g's trainability


def test_law_mistakes_are_told_apart():
    """Every pair of catalogued law mistakes differs on some visible case (pass/fail or the returned value)."""
    from gradelib.checks.framework import _explains

    results = {m.name: checks.check_acceleration_law(m.impl) for m in checks.lesson05.LAW_MISTAKES}
    for a, ra in results.items():
        for b, rb in results.items():
            if a != b:
                assert not _explains(rb, ra), (a, b)


def test_hidden_law_cases_catch_the_mistakes():
    """Every law mistake but the frozen g (a property, not a value) fails a hidden case too: the random batches
    hold held and sliding clips, and g_init is never 9.81 there."""
    for mistake in checks.lesson05.LAW_MISTAKES:
        result = checks.check_acceleration_law(mistake.impl)
        hidden = [status for label, status, _ in result.rows if label.startswith("hidden")]
        assert len(hidden) == 3
        assert (hidden == ["passed"] * 3) == (mistake.name == "g not trainable"), (mistake.name, hidden)


def test_law_check_accepts_every_clamp():
    for clamp in (lambda ops, x: ops.relu(x), lambda ops, x: ops.maximum(x, 0.0), lambda ops, x: ops.where(x > 0, x, 0.0)):
        law = _law_class(lambda ops, g, mu, th, c=clamp: c(ops, g * (ops.sin(th) - mu * ops.cos(th))))
        result = checks.check_acceleration_law(law)
        assert result.score == result.total == 9, repr(result)
    expanded = _law_class(lambda ops, g, mu, th: ops.maximum(g * ops.sin(th) - g * mu * ops.cos(th), 0.0))
    via_tan = _law_class(lambda ops, g, mu, th: ops.relu(g * ops.cos(th) * (ops.tan(th) - mu)))
    for law in (expanded, via_tan):
        result = checks.check_acceleration_law(law)
        assert result.score == result.total == 9, repr(result)


def _flat(ops, y, yh):
    return ops.reshape(yh, (-1,)) - ops.reshape(y, (-1,))


def _student_losses():
    keras, tf = physics._keras()
    ops = keras.ops
    return {
        "mean square": [lambda y, yh: ops.mean(ops.square(_flat(ops, y, yh))), lambda y, yh: keras.losses.MeanSquaredError()(y, yh)],
        "root mean square": [lambda y, yh: ops.sqrt(ops.mean(ops.square(_flat(ops, y, yh))))],
        "l2_loss": [lambda y, yh: tf.nn.l2_loss(tf.reshape(y, [-1]) - tf.reshape(yh, [-1]))],
        "squared norm": [lambda y, yh: tf.reduce_sum(tf.square(y - yh))],
        "L1": [lambda y, yh: tf.reduce_sum(tf.abs(y - yh))],
        "no epsilon": [lambda y, yh: ops.sqrt(ops.sum(ops.square(_flat(ops, y, yh)))), lambda y, yh: tf.norm(tf.reshape(y - yh, [-1])),
                       lambda y, yh: ops.sqrt(ops.sum(ops.square(_flat(ops, y, yh)))) + 1e-12],  # the constant outside the root
        "per sample": [lambda y, yh: ops.sqrt(ops.sum(ops.square(y - yh), axis=-1))],
        "no gradient": [lambda y, yh: ops.sqrt(ops.sum(ops.square(_flat(ops, y, ops.stop_gradient(yh)))) + 1e-12)],
    }


@pytest.mark.parametrize("mistake", checks.lesson05.LOSS_MISTAKES, ids=lambda m: m.name)
def test_each_loss_mistake_fails_with_its_own_diagnosis(mistake):
    for fn in [mistake.impl] + _student_losses()[mistake.name]:
        result = checks.check_loss(fn)
        assert result.score < result.total and result.diagnosis == mistake.message, (mistake.name, repr(result))
        hidden = [status for label, status, _ in result.rows if label.startswith("hidden")]
        assert len(hidden) == 3 and (hidden != ["passed"] * 3) == (mistake.name != "no epsilon"), mistake.name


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
        lambda y, yh: ops.sqrt(ops.sum(flat(y, yh) * flat(y, yh)) + 1e-6),
    ]
    for fn in correct:
        result = checks.check_loss(fn)
        assert result.score == result.total == 9, repr(result)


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


def _student_models():
    keras, tf = physics._keras()
    L = keras.layers

    def law_on(pair):  # the law applied to [mu, th] rewired: pair(mu, th, features)
        img = keras.Input((64, 64, 3), name="img")
        th = keras.Input((1,), name="th")
        x = L.Flatten()(L.MaxPooling2D(8)(L.Rescaling(1 / 255)(img)))
        mu = L.Dense(1, use_bias=False, name="mu")(L.Dense(32, activation="softmax", name="p_class")(x))
        return keras.Model(inputs={"img": img, "th": th}, outputs=physics.AccelerationLaw(name="a")(pair(mu, th, x)))

    return {
        "p_class relu": [lambda: tiny_model(p_head=L.Dense(32, activation="relu", name="p_class"))],
        "p_class linear": [lambda: tiny_model(p_head=L.Dense(32, name="p_class"))],
        "mu activation": [lambda: tiny_model(mu_layer=L.Dense(1, activation="sigmoid", name="mu"))],
        "mu on features": [lambda: tiny_model(mu_on_features=True)],
        "theta not wired": [lambda: law_on(lambda mu, th, x: [mu, L.Dense(1)(x)])],
        "law inputs swapped": [lambda: law_on(lambda mu, th, x: [th, mu])],
        "p_class misnamed": [lambda: tiny_model(names=("probs", "a"))],
        "mu misnamed": [lambda: tiny_model(mu_layer=L.Dense(1, use_bias=False, name="mu_class"))],
    }


@pytest.mark.parametrize("mistake", checks.lesson05.MODEL_MISTAKES, ids=lambda m: m.name)
def test_each_model_mistake_fails_with_its_own_diagnosis(mistake):
    for build in [mistake.impl] + _student_models()[mistake.name]:
        result = checks.check_model(build)
        assert result.score < result.total and result.diagnosis == mistake.message, (mistake.name, repr(result))


def test_model_mistakes_outside_the_catalogue_get_the_case_hint():
    keras, _ = physics._keras()
    assert failed_with(checks.check_model(lambda: tiny_model(names=("p_class", "accel"))), "layers img, th, p_class, mu, a", "name the layers")
    with_bias = lambda: tiny_model(mu_layer=keras.layers.Dense(1, use_bias=True, name="mu"))  # noqa: E731
    assert checks.check_model(with_bias).score == 5  # a bias is redundant under the softmax: accepted


def test_model_check_accepts_a_bias_on_mu():
    """sum_i p_i w_i + b = sum_i p_i (w_i + b) because sum_i p_i = 1: the bias only shifts every mu_i."""
    keras, _ = physics._keras()
    model = tiny_model(mu_layer=keras.layers.Dense(1, use_bias=True, name="mu", bias_initializer=keras.initializers.Constant(0.07)))
    assert model.get_layer("mu").get_weights()[1][0] == pytest.approx(0.07)
    result = checks.check_model(lambda: model)
    assert result.score == result.total == 5, repr(result)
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
    assert checks.check_model(lambda: model).score == 5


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
    assert result.score == result.total == 9, repr(result)


def test_starter_style_law_mutants_fail_with_their_diagnosis():
    lesson05 = checks.lesson05
    unclamped = checks.check_acceleration_law(_starter_law(lambda tf, g, mu, th: g * (tf.sin(th) - mu * tf.cos(th))))
    assert unclamped.diagnosis == lesson05.NO_CLAMP.message and "max(0, sin theta - mu cos theta)" in repr(unclamped)
    assert [label for label, status, _ in unclamped.rows if status != "passed" and not label.startswith("hidden")] == [
        "held: theta = 10 deg, mu = 0.3 (a = 0)", "a batch of three (10, 20, 30 deg)"]
    constant = checks.check_acceleration_law(_starter_law(lambda tf, g, mu, th: 16.0 * tf.maximum(tf.sin(th) - mu * tf.cos(th), 0.0)))
    assert constant.diagnosis == lesson05.G_CONSTANT_16.message and constant.score == 1
    degrees = checks.check_acceleration_law(
        _starter_law(lambda tf, g, mu, th: g * tf.maximum(tf.sin(th * 180 / np.pi) - mu * tf.cos(th * 180 / np.pi), 0.0)))
    assert degrees.diagnosis == lesson05.TO_DEGREES.message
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
        assert result.score == result.total == 9, repr(result)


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
        assert result.score == result.total == 5, repr(result)


def test_starter_style_model_mutant_fails():
    keras, tf = physics._keras()

    def relu_classes():
        img_input = tf.keras.Input(shape=(64, 64, 3), name="img")
        th = tf.keras.Input(shape=(1,), name="th")
        p_class = tf.keras.layers.Dense(32, activation="relu", name="p_class")(tf.keras.layers.Flatten()(img_input))
        mu = tf.keras.layers.Dense(1, name="mu")(p_class)
        return tf.keras.Model(inputs=[img_input, th], outputs=_starter_law(STARTER_LAWS["tf.maximum"])(name="a")((mu, th)))

    result = checks.check_model(relu_classes)
    assert result.diagnosis == checks.lesson05.P_RELU.message and result.score == result.total - 1


# ---------------------------------------------------------------- the course's references are refused while a check runs
@pytest.mark.guarded
def test_references_are_refused():
    keras, _ = physics._keras()

    class Sub(physics.AccelerationLaw):  # the reference under another name
        pass

    # the layer class: refused too, but Keras' Layer.__new__ reads the guarded __init__'s argument list (the guard's stand-in
    # takes *args, **kwargs) and fails first with an IndexError, so the message is Keras' (reported as a framework change)
    for answer in (physics.AccelerationLaw, Sub):
        assert checks.check_acceleration_law(answer).score == 0
    for check, answer in [(checks.check_loss, physics.loss), (checks.check_loss, physics.hinge_loss),
                          (checks.check_loss, lambda y, yh: physics.batch_l2(np.ravel(y), np.ravel(yh), batch_size=np.size(y))),
                          (checks.check_model, physics.build_model), (checks.check_model, lambda: physics.build_baseline_model())]:
        result = check(answer)
        assert result.score == 0 and any("write it yourself" in message for _, _, message in result.rows), repr(result)
    # the worked answers' forms, written without the references, still score full marks under the guard
    assert checks.check_model(lambda: tiny_model()).score == 5  # physics.AccelerationLaw is allowed in the model exercise
