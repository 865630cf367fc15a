"""The exercise checks: full marks for the reference, the intended hint for realistic mistakes."""

import numpy as np
import pytest
from scipy.optimize import linprog

from gradelib import checks, closure


def rows(result):
    return {label: (status, message) for label, status, message in result.rows}


def failed_with(result, case_label, hint_fragment):
    status, message = rows(result)[case_label]
    return status in ("FAILED", "error") and hint_fragment in message


def test_sealed_values_are_up_to_date():
    """Hashes must match exactly; projections to 1e-8 (solver results differ in the last digits
    depending on which problems the cached solver saw before; the checks compare to 1e-6)."""
    from gradelib import _sealed

    fresh = {}
    exec(checks.sealed_source(), fresh)
    assert set(fresh["SEALED"]) == set(_sealed.SEALED), "run: python -m gradelib.checks --regenerate"
    for key, value in fresh["SEALED"].items():
        stored = _sealed.SEALED[key]
        if "hash" in value:
            assert stored == value, f"{key}: run python -m gradelib.checks --regenerate"
        else:
            assert stored["shape"] == value["shape"] and np.allclose(stored["proj"], value["proj"], rtol=0, atol=1e-8), key


REFERENCE = {
    "check_wrench": closure.wrench,
    "check_cone_edges": closure.cone_edges,
    "check_form_closure": closure.is_in_form_closure,
    "check_force_closure": closure.is_in_force_closure,
    "check_two_contact": closure.two_contact_force_closure,
    "check_min_friction_square": lambda h, c: c / h,
}


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_reference_scores_full_marks(name):
    result = getattr(checks, name)(REFERENCE[name])
    assert result.score == result.total > 3, repr(result)


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_stub_is_not_attempted(name):
    def stub(*args):
        raise NotImplementedError

    result = getattr(checks, name)(stub)
    assert result.score == 0 and not result.attempted
    assert "not attempted" in repr(result)


def test_hidden_expected_values_never_printed():
    def wrong(f, p):
        return np.zeros(3) + 12345.678

    text = repr(checks.check_wrench(wrong))
    assert "expected" in text  # visible cases show expected values
    hidden_lines = [line for line in text.splitlines() if "hidden case" in line]
    assert hidden_lines and all("expected" not in line and "12345" not in line for line in hidden_lines)


# ---------------------------------------------------------------- realistic mistakes
def wrench_f_cross_p(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    tau = f[0] * p[1] - f[1] * p[0] if f.size == 2 else np.cross(f, p)
    return np.r_[f, tau]


def wrench_torque_first(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    return np.r_[closure.wrench(f, p)[f.size :], f]


def wrench_no_asarray(f, p):
    return f + [f[0] * p[1] - f[1] * p[0]] if len(f) == 2 else closure.wrench(f, p)


def test_wrench_mistakes_get_their_hints():
    assert failed_with(checks.check_wrench(wrench_f_cross_p), "planar torque sign", "order of the cross product")
    assert failed_with(checks.check_wrench(wrench_torque_first), "spatial layout", "force first")
    assert failed_with(checks.check_wrench(wrench_no_asarray), "lists as input", "np.asarray")


def edges_unscaled_tangent(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return f[None]
    T = closure.contact_frame(f)
    if f.size == 2:
        return np.array([f + mu * T[:, 0], f - mu * T[:, 0]])
    return np.array([f + mu * (np.cos(a) * T[:, 0] + np.sin(a) * T[:, 1]) for a in np.arange(4) * np.pi / 2])


def edges_mu_zero_four_copies(f, mu):
    f = np.asarray(f, float)
    return closure._edges(f, np.asarray(mu), 4) if f.size == 3 else closure.cone_edges(f, mu)


def edges_uneven(f, mu):
    f = np.asarray(f, float)
    if mu == 0 or f.size == 2:
        return closure.cone_edges(f, mu)
    T = closure.contact_frame(f)
    n = np.linalg.norm(f)
    return np.array([f + mu * n * (np.cos(a) * T[:, 0] + np.sin(a) * T[:, 1]) for a in (0, 1, 2, 4)])


def test_cone_edge_mistakes_get_their_hints():
    assert failed_with(checks.check_cone_edges(edges_unscaled_tangent), "planar edges", "scale the tangent by |f|")
    assert failed_with(checks.check_cone_edges(edges_unscaled_tangent), "spatial edges on the cone", "not on the cone")
    assert failed_with(checks.check_cone_edges(edges_mu_zero_four_copies), "mu = 0", "single edge")
    assert failed_with(checks.check_cone_edges(edges_uneven), "tilted force, 4 edges", "evenly spaced")


def _lp_only(F):
    res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), bounds=(1, None), method="highs")
    return res.status == 0


def form_without_rank(normals, points):
    return _lp_only(closure.grasp_wrench_matrix(normals, points))


def form_k_nonnegative(normals, points):
    F = closure.grasp_wrench_matrix(normals, points)
    res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), bounds=(0, None), method="highs")
    return np.linalg.matrix_rank(F) == F.shape[0] and res.status == 0  # k = 0 is always feasible


def form_planar_only(normals, points):
    normals = np.asarray(normals, float)
    if normals.shape[1] == 3:
        raise ValueError("planar only")
    return closure.is_in_form_closure(normals, points)


def test_form_closure_mistakes_get_their_hints():
    assert failed_with(checks.check_form_closure(form_without_rank), "collinear opposed fingers", "missing rank test")
    assert failed_with(checks.check_form_closure(form_k_nonnegative), "three planar contacts", "at least 4")
    assert failed_with(checks.check_form_closure(form_planar_only), "cube, seven contacts", "spatial case")


def force_ignores_friction(forces, points, mus):
    return closure.is_in_form_closure(forces, points)


def force_k_nonnegative_tolerance(forces, points, mus):
    F = closure.grasp_wrench_matrix(forces, points, mus)
    res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), bounds=(1e-12, None), method="highs")
    return np.linalg.matrix_rank(F) == F.shape[0] and res.status == 0


def force_frictionless_gets_edges(forces, points, mus):
    mus = np.broadcast_to(np.asarray(mus, float), (len(forces),))
    return closure.is_in_force_closure(forces, points, np.where(mus == 0, 1e-3, mus))


def test_force_closure_mistakes_get_their_hints():
    assert failed_with(checks.check_force_closure(force_ignores_friction), "antipodal pair, mu = 0.5", "cone edges")
    assert failed_with(checks.check_force_closure(force_k_nonnegative_tolerance), "square, mu at threshold", "strict")
    assert failed_with(checks.check_force_closure(force_frictionless_gets_edges), "antipodal pair, mu = 0", "only its normal")


def two_uses_mu_as_angle(points, normals, mus):
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    u = points[..., 1, :] - points[..., 0, :]
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    mus = np.broadcast_to(mus, points.shape[:-1])
    a0 = np.arccos(np.clip(np.sum(n[..., 0, :] * u, -1), -1, 1))
    a1 = np.arccos(np.clip(np.sum(n[..., 1, :] * -u, -1), -1, 1))
    return (a0 < mus[..., 0]) & (a1 < mus[..., 1])


def two_non_strict(points, normals, mus):
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    u = points[..., 1, :] - points[..., 0, :]
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    lim = 1 / np.sqrt(1 + np.broadcast_to(np.asarray(mus, float), points.shape[:-1]) ** 2)
    c0, c1 = np.sum(n[..., 0, :] * u, -1), np.sum(n[..., 1, :] * u, -1)
    return ((c0 >= lim[..., 0]) & (-c1 >= lim[..., 1])) | ((-c0 >= lim[..., 0]) & (c1 >= lim[..., 1]))


def two_not_vectorised(points, normals, mus):
    if np.asarray(points).ndim > 2:
        raise ValueError("one grasp only")
    return closure.two_contact_force_closure(points, normals, mus)


def test_two_contact_mistakes_get_their_hints():
    assert failed_with(checks.check_two_contact(two_uses_mu_as_angle), "line outside one cone", "atan(mu)")
    assert failed_with(checks.check_two_contact(two_non_strict), "mu = 0", "strict inequality")
    assert failed_with(checks.check_two_contact(two_not_vectorised), "stack of three grasps", "stacks of grasps")
    squeeze_only = lambda p, n, mu: closure.two_contact_force_closure(p, n, mu) & ~closure.two_contact_force_closure(p, -np.asarray(n, float), mu)
    assert failed_with(checks.check_two_contact(squeeze_only), "expanding pair", "expanding grasp")


def test_min_friction_mistakes():
    inverted = checks.check_min_friction_square(lambda h, c: h / c)
    assert inverted.score == 0
    assert "which length goes on top" in rows(inverted)["hidden case 2"][1]
    assert checks.check_min_friction_square(lambda h, c: c / (2 * h)).score == 0
    as_angle = checks.check_min_friction_square(lambda h, c: np.arctan(c / h))  # an angle, not a coefficient
    assert failed_with(as_angle, "h = 1, c = 1/2", "the line from f1")
    half = checks.check_min_friction_square(lambda h, c: c / (2 * h))
    assert failed_with(half, "h = 1, c = 1/2", "meet at (c, h)")


# ---------------------------------------------------------------- lesson 04
from gradelib import socp  # noqa: E402
from gradelib.geometry import cross_matrix  # noqa: E402


def test_lesson_04_references_score_full_marks():
    for check, ref in [(checks.check_grasp_map, socp.grasp_map), (checks.check_canonical_form, socp.socp_canonical_form),
                       (checks.check_grasp_optimization, socp.grasp_optimization), (checks.check_precompute, socp.precompute_force_closure)]:
        result = check(ref)
        assert result.score == result.total >= 4, repr(result)


def map_f_cross_p(normals, points):
    Phi = socp.grasp_map(normals, points)
    d = np.asarray(points).shape[1]
    Phi[d:] *= -1  # torque rows with the wrong sign
    return Phi


def map_interleaved(normals, points):
    Phi = socp.grasp_map(normals, points)
    d = np.asarray(points).shape[1]
    M = len(points)
    order = np.arange(M * d).reshape(M, d).T.ravel()
    return Phi[:, order]


def map_no_frame(normals, points):
    n, p = np.asarray(normals, float), np.asarray(points, float)
    if n.shape[1] == 2:
        return np.vstack([np.hstack([np.eye(2)] * len(p)), np.concatenate([[-q[1], q[0]] for q in p])])
    return np.vstack([np.hstack([np.eye(3)] * len(p)), np.hstack([cross_matrix(q) for q in p])])


def test_grasp_map_mistakes():
    assert failed_with(checks.check_grasp_map(map_f_cross_p), "planar, one contact", "torque row")
    assert failed_with(checks.check_grasp_map(map_interleaved), "two contacts side by side", "contact by contact")
    assert failed_with(checks.check_grasp_map(map_no_frame), "spatial, one contact", "stack T_i")


def canonical_wrong_sign(*args):
    data = socp.socp_canonical_form(*args)
    return data.h, data.A, data.b, data.c, data.d, data.F, -data.g


def canonical_no_epigraph(*args):
    data = socp.socp_canonical_form(*args)
    M = len(data.A) // 2
    h = np.zeros_like(data.h)
    h[[i * 3 + 2 for i in range(M)]] = 1.0  # minimise the sum of normal forces instead
    return h, data.A[:M], data.b[:M], data.c[:M], data.d[:M], data.F, data.g


def canonical_friction_only_normal(*args):
    data = socp.socp_canonical_form(*args)
    M = len(data.A) // 2
    c = [ci / max(ci.max(), 1e-12) for ci in data.c[:M]] + data.c[M:]  # mu dropped: ||f_t|| <= f_n
    return data.h, data.A, data.b, c, data.d, data.F, data.g


def test_canonical_form_mistakes():
    assert failed_with(checks.check_canonical_form(canonical_wrong_sign), "equality constraints", "g = -w_ext")
    r = checks.check_canonical_form(canonical_no_epigraph)
    assert failed_with(r, "objective picks s", "h = e_s") and failed_with(r, "sizes for two contacts", "2M = 4 cones")
    assert failed_with(checks.check_canonical_form(canonical_friction_only_normal), "solves the two-finger hold", "friction cones")


def optimization_local_frame(n, p, mu, w):
    n = np.asarray(n, float)
    world = socp.grasp_optimization(n, p, mu, w)
    return np.einsum("mji,mj->mi", socp.contact_frame(n), world)  # returns local forces


def optimization_sum_norms(n, p, mu, w):
    import cvxpy as cp

    n, p = np.asarray(n, float), np.asarray(p, float)
    M, d = n.shape
    Phi = socp.grasp_map(n, p)
    f = cp.Variable(M * d)
    cons = [Phi @ f + w == 0] + [cp.norm(f[i * d : i * d + d - 1]) <= mu * f[i * d + d - 1] for i in range(M)]
    cp.Problem(cp.Minimize(cp.sum(f[d - 1 :: d])), cons).solve(solver=cp.CLARABEL)
    return np.einsum("mij,mj->mi", socp.contact_frame(n), f.value.reshape(M, d))


def optimization_wrong_sign(n, p, mu, w):
    return socp.grasp_optimization(n, p, mu, -np.asarray(w, float))  # solves Phi f = w_ext


def test_grasp_optimization_mistakes():
    assert failed_with(checks.check_grasp_optimization(optimization_wrong_sign), "equilibrium and cones (3-D)", "Phi f + w_ext = 0")
    assert failed_with(checks.check_grasp_optimization(optimization_local_frame), "homework planar case", "world-frame")
    assert failed_with(checks.check_grasp_optimization(optimization_sum_norms), "three fingers, min-max optimum", "max_i ||f_i||")


def precompute_positive_only(n, p, mu):
    fc = socp.precompute_force_closure(n, p, mu)

    def f(w):
        w = np.asarray(w, float)
        return fc(np.maximum(w, 0.0))  # ignores the negative parts

    return f


def precompute_abs(n, p, mu):
    fc = socp.precompute_force_closure(n, p, mu)
    plus = fc.solutions[0::2]

    def f(w):
        return np.einsum("j,jmd->md", np.abs(np.asarray(w, float)), plus)  # |w_j| f_j^+ for every sign

    return f


def precompute_signed(n, p, mu):
    fc = socp.precompute_force_closure(n, p, mu)
    plus = fc.solutions[0::2]
    return lambda w: np.einsum("j,jmd->md", np.asarray(w, float), plus)  # w_j f_j^+ with signed w_j


def precompute_resolve_each(n, p, mu):
    return lambda w: socp.grasp_optimization(n, p, mu, w) * 1.0 + 0.0


def test_precompute_mistakes():
    assert failed_with(checks.check_precompute(precompute_positive_only), "negative components", "(x)- = max(0, -x)")
    assert failed_with(checks.check_precompute(precompute_abs), "balances random wrenches", "positive and negative parts")
    assert failed_with(checks.check_precompute(precompute_signed), "negative components", "(x)- = max(0, -x)")
    # solving the SOCP every time is optimal, not the heuristic: it passes the bound and balance cases
    assert checks.check_precompute(precompute_resolve_each).score >= 3


def test_every_quiz_has_exactly_one_right_option():
    for qid, (question, options, explanation) in checks.QUIZZES.items():
        right = [k for k in options if checks.quiz(qid, lambda k=k: k).score == 1]
        assert len(right) == 1, qid
        wrong = next(k for k in options if k != right[0])
        result = checks.quiz(qid, lambda: wrong)
        assert result.score == 0 and explanation in result.rows[0][2]
    assert checks.quiz("01.1", lambda: "z").rows[0][1] == "FAILED"


# ---------------------------------------------------------------- lesson 05
from gradelib import physics  # noqa: E402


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


def test_law_mistakes():
    degrees = _law_class(lambda ops, g, mu, th: g * (ops.sin(th * 180 / np.pi) - mu * ops.cos(th * 180 / np.pi)))
    assert failed_with(checks.check_acceleration_law(degrees), "theta = 20 deg, mu = 0.2", "radians")
    plus = _law_class(lambda ops, g, mu, th: g * (ops.sin(th) + mu * ops.cos(th)))
    assert failed_with(checks.check_acceleration_law(plus), "theta = 20 deg, mu = 0.2", "sin theta - mu cos theta")
    frozen = _law_class(lambda ops, g, mu, th: g * (ops.sin(th) - mu * ops.cos(th)), trainable=False)
    assert failed_with(checks.check_acceleration_law(frozen), "g is a trainable weight", "add_weight")
    fixed = _law_class(lambda ops, g, mu, th: g * (ops.sin(th) - mu * ops.cos(th)), use_init=False)
    assert failed_with(checks.check_acceleration_law(fixed), "g starts at g_init", "g_init")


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


def test_model_mistakes():
    keras, _ = physics._keras()
    L = keras.layers

    def build(p_act="softmax", mu_bias=False, names=("p_class", "mu", "a"), units=32):
        img = keras.Input((64, 64, 3), name="img")
        th = keras.Input((1,), name="th")
        x = L.Flatten()(L.MaxPooling2D(8)(L.Rescaling(1 / 255)(img)))
        p = L.Dense(units, activation=p_act, name=names[0])(x)
        mu = L.Dense(1, use_bias=mu_bias, name=names[1])(p)
        a = physics.AccelerationLaw(name=names[2])([mu, th])
        return keras.Model(inputs={"img": img, "th": th}, outputs=a)

    assert failed_with(checks.check_model(lambda: build(names=("probs", "mu", "a"))), "layers img, th, p_class, mu, a", "name the layers")
    assert failed_with(checks.check_model(lambda: build(p_act="relu")), "p_class is a softmax over 32", "softmax")
    assert failed_with(checks.check_model(lambda: build(mu_bias=True)), "mu = sum_i p_i mu_i", "use_bias=False")


# ---------------------------------------------------------------- lessons 09 and 10
from gradelib import servo  # noqa: E402


def impedance_ref(x, v, f, x_d, M, B, K, m):
    return m * ((-f - B * v - K * (x - x_d)) / M) + f


def test_lesson_09_10_references_score_full_marks():
    metrics = lambda M, B, K, ke, xd, xe: (B / (2 * np.sqrt(M * (K + ke))), np.sqrt((K + ke) / M), K * ke / (K + ke) * (xd - xe))  # noqa: E731
    for check, ref in [(checks.check_impedance_law, impedance_ref), (checks.check_contact_metrics, metrics),
                       (checks.check_interaction_matrix, servo.interaction_matrix),
                       (checks.check_ibvs_step, lambda s, ss, Z, g: servo.ibvs_step(s, ss, Z, gain=g))]:
        result = check(ref)
        assert result.score == result.total >= 3, repr(result)


def test_impedance_mistakes():
    seed_signs = lambda x, v, f, x_d, M, B, K, m: m * ((-f - B * (0 - v) - K * (x_d - x)) / M) + f  # noqa: E731
    assert failed_with(checks.check_impedance_law(seed_signs), "free space, behind x_d", "pulls x toward x_d")
    no_cancel = lambda x, v, f, x_d, M, B, K, m: m * ((-f - B * v - K * (x - x_d)) / M)  # noqa: E731
    assert failed_with(checks.check_impedance_law(no_cancel), "in contact", "F_ext = -f_meas")
    no_mass = lambda x, v, f, x_d, M, B, K, m: ((-f - B * v - K * (x - x_d)) / M) + f  # noqa: E731
    assert failed_with(checks.check_impedance_law(no_mass), "a heavier robot", "mass m")


def test_contact_metric_mistakes():
    no_wall = lambda M, B, K, ke, xd, xe: (B / (2 * np.sqrt(M * K)), np.sqrt(K / M), K * ke / (K + ke) * (xd - xe))  # noqa: E731
    assert failed_with(checks.check_contact_metrics(no_wall), "damping ratio", "adds to K_d")
    parallel = lambda M, B, K, ke, xd, xe: (B / (2 * np.sqrt(M * (K + ke))), np.sqrt((K + ke) / M), (K + ke) * (xd - xe))  # noqa: E731
    assert failed_with(checks.check_contact_metrics(parallel), "steady contact force", "springs in series")
    no_offset = lambda M, B, K, ke, xd, xe: (B / (2 * np.sqrt(M * (K + ke))), np.sqrt((K + ke) / M), K * ke / (K + ke) * xd)  # noqa: E731
    r = checks.check_contact_metrics(no_offset)
    assert rows(r)["hidden case 1"][0] == "FAILED" and "x_d - x_e" in rows(r)["hidden case 1"][1]


def seed_L(x, y, Z):
    return np.array([[-1 / Z, 0, x / Z, x * y / Z, -(1 + x**2 / Z**2), y / Z], [0, -1 / Z, y / Z, 1 + y**2 / Z**2, -x * y / Z**2, -x / Z]])


def test_interaction_matrix_mistakes():
    assert failed_with(checks.check_interaction_matrix(seed_L), "the published case (normalised)", "no 1/Z")
    flipped = lambda x, y, Z: -servo.interaction_matrix(x, y, Z)  # noqa: E731
    assert failed_with(checks.check_interaction_matrix(flipped), "feature at the image centre", "-1/Z")
    transposed = lambda x, y, Z: servo.interaction_matrix(x, y, Z).T  # noqa: E731
    assert failed_with(checks.check_interaction_matrix(transposed), "shape (2, 6)", "2 x 6")


def test_ibvs_mistakes():
    seed_error = lambda s, ss, Z, g: servo.ibvs_step(ss, s, Z, gain=g, depth="desired", Z_star=Z)  # noqa: E731
    assert failed_with(checks.check_ibvs_step(seed_error), "the error shrinks", "e = s - s*")
    no_gain = lambda s, ss, Z, g: servo.ibvs_step(s, ss, Z, gain=1.0)  # noqa: E731
    assert failed_with(checks.check_ibvs_step(no_gain), "proportional to the gain", "linear in the gain")

    def transpose_not_pinv(s, ss, Z, g):
        L = np.vstack([servo.interaction_matrix(x, y, z) for (x, y), z in zip(s, Z)])
        return -g * 50.0 * L.T @ (np.asarray(s) - np.asarray(ss)).ravel()  # a gradient step, badly scaled

    assert failed_with(checks.check_ibvs_step(transpose_not_pinv), "four points converge", "pseudo-inverse")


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


def test_canonical_form_accepts_valid_alternatives():
    def s_first(*args):  # x = [s; f]
        d = socp.socp_canonical_form(*args)
        perm = np.r_[len(d.h) - 1, np.arange(len(d.h) - 1)]
        return d.h[perm], [A[:, perm] for A in d.A], d.b, [c[perm] for c in d.c], d.d, d.F[:, perm], d.g

    def negated_equality(*args):  # -F x = -g
        d = socp.socp_canonical_form(*args)
        return d.h, d.A, d.b, d.c, d.d, -d.F, -d.g

    for fn in (s_first, negated_equality):
        result = checks.check_canonical_form(fn)
        assert result.score == result.total, repr(result)


def test_impedance_contact_case_catches_a_missing_force_term():
    no_force = lambda x, v, f, x_d, M, B, K, m: m * ((-B * v - K * (x - x_d)) / M)  # noqa: E731
    assert failed_with(checks.check_impedance_law(no_force), "in contact", "F_ext = -f_meas")
    wrong_sign = lambda x, v, f, x_d, M, B, K, m: m * ((f - B * v - K * (x - x_d)) / M) - f  # noqa: E731
    assert failed_with(checks.check_impedance_law(wrong_sign), "in contact", "F_ext = -f_meas")


def test_model_check_accepts_a_separate_softmax_layer():
    keras, _ = physics._keras()
    L = keras.layers
    img = keras.Input((64, 64, 3), name="img")
    th = keras.Input((1,), name="th")
    x = L.Flatten()(L.MaxPooling2D(8)(L.Rescaling(1 / 255)(img)))
    p = L.Softmax(name="p_class")(L.Dense(32)(x))
    mu = L.Dense(1, use_bias=False, name="mu")(p)
    model = keras.Model(inputs={"img": img, "th": th}, outputs=physics.AccelerationLaw(name="a")([mu, th]))
    assert checks.check_model(lambda: model).score == 4


# ---------------------------------------------------------------- lesson 06
from gradelib import metrics  # noqa: E402


def test_ferrari_canny_check_and_mistakes():
    ref = lambda f, p, mu, rho: metrics.ferrari_canny(f, p, mu, "L1", 8, rho)  # noqa: E731
    assert checks.check_ferrari_canny(ref).score == 4
    no_scale = lambda f, p, mu, rho: metrics.ferrari_canny(f, p, mu, "L1", 8, 1.0)  # noqa: E731
    assert failed_with(checks.check_ferrari_canny(no_scale), "torque scale 0.1 m", "divide every torque")

    def signed(f, p, mu, rho):  # returns the (negative) signed distance outside closure
        W = metrics.edge_wrenches(f, p, mu, 8, rho).reshape(-1, 3 if np.shape(f)[1] == 2 else 6)
        from scipy.spatial import ConvexHull

        try:
            return float((-ConvexHull(W).equations[:, -1]).min())
        except Exception:
            return -1.0

    assert failed_with(checks.check_ferrari_canny(signed), "not force closure", "not negative")
    centroid = lambda f, p, mu, rho: float(np.linalg.norm(metrics.edge_wrenches(f, p, mu, 8, rho).reshape(-1, np.shape(f)[1] + 1 if np.shape(f)[1] == 2 else 6).mean(axis=0)))  # noqa: E731
    assert failed_with(checks.check_ferrari_canny(centroid), "planar antipodal pair", "nearest facet")


# ---------------------------------------------------------------- lesson 07
from gradelib import planning  # noqa: E402


def test_grasp_frame_check_and_mistakes():
    assert checks.check_grasp_frame(planning.grasp_frame).score == 4

    def left_handed(c1, c2, com):
        X = planning.grasp_frame(c1, c2, com)
        X[:3, 0] *= -1  # x = z cross y
        return X

    def y_reversed(c1, c2, com):
        return planning.grasp_frame(c2, c1, com)

    def z_not_orthogonalised(c1, c2, com):
        X = planning.grasp_frame(c1, c2, com)
        z = np.asarray(com, float) - X[:3, 3]
        X[:3, 2] = z / np.linalg.norm(z)
        return X

    def origin_at_first_contact(c1, c2, com):
        X = planning.grasp_frame(c1, c2, com)
        X[:3, 3] = c1
        return X

    assert failed_with(checks.check_grasp_frame(left_handed), "a right-handed rotation", "determinant +1")
    assert failed_with(checks.check_grasp_frame(y_reversed), "y along the contact line", "from the first contact")
    assert failed_with(checks.check_grasp_frame(z_not_orthogonalised), "z toward the centre of mass", "y component removed")
    assert failed_with(checks.check_grasp_frame(origin_at_first_contact), "origin at the midpoint", "midpoint")


# ---------------------------------------------------------------- lesson 08
def test_antipodal_check_and_mistakes():
    def ref(p1, p2, n1, n2, mu):
        return planning.antipodal_pairs(np.array([p1, p2], float), np.array([n1, n2], float), mu, width=(0, 1), count=2).size > 0

    assert checks.check_antipodal(ref).score == 4

    def textbook(p1, p2, n1, n2, mu):  # outward normals used as if inward, fixed 60-degree cone
        u = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
        return bool(np.dot(n1, u) > 0.5 and np.dot(n2, -u) > 0.5)

    def fixed_cone(p1, p2, n1, n2, mu):  # right orientation, wrong half-angle
        u = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
        return bool(-np.dot(n1, u) > 0.5 and np.dot(n2, u) > 0.5)

    def mu_as_angle(p1, p2, n1, n2, mu):
        u = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
        n1 = np.asarray(n1, float) / np.linalg.norm(n1)
        return bool(np.arccos(-n1 @ u) < np.degrees(mu) and np.arccos(np.asarray(n2) @ u) < np.degrees(mu))

    assert failed_with(checks.check_antipodal(textbook), "opposite box faces", "inward normals")
    assert failed_with(checks.check_antipodal(fixed_cone), "20 degrees off, mu = 0.3", "not a fixed 60 deg")
    assert failed_with(checks.check_antipodal(mu_as_angle), "20 degrees off, mu = 0.3", "atan(mu)")


# ---------------------------------------------------------------- lesson 11
def test_roc_auc_check_and_mistakes():
    from gradelib.metrics import roc_auc

    assert checks.check_roc_auc(roc_auc).score == 4

    def strict(scores, labels):  # ties counted as losses
        s, y = np.asarray(scores, float), np.asarray(labels, bool)
        return float(np.mean([a > b for a in s[y] for b in s[~y]]))

    def folded(scores, labels):  # the sklearn habit of flipping a "bad" metric
        a = roc_auc(scores, labels)
        return max(a, 1 - a)

    def accuracy(scores, labels):  # a threshold at the median instead of ranking
        s, y = np.asarray(scores, float), np.asarray(labels, bool)
        return float(np.mean((s > np.median(s)) == y))

    assert failed_with(checks.check_roc_auc(strict), "a tie between a success and a failure", "1/2")
    assert failed_with(checks.check_roc_auc(folded), "positives score lower", "max(AUC, 1 - AUC)")
    assert failed_with(checks.check_roc_auc(accuracy), "a tie between a success and a failure", "1/2")
