"""gradelib.control against second-order theory. Step dt = 1e-4 s: with w_n <= 100 rad/s the
semi-implicit Euler phase error is w_n dt <= 1e-2 per period, so 2% tolerances on overshoot
and steady state are ample; settling times are compared with the 4 / (zeta w_n) envelope
estimate, which is itself only approximate (within 20%)."""

import numpy as np
import pytest

from gradelib.control import (
    AdmittanceController,
    HybridController,
    ImpedanceController,
    PIDForceController,
    Wall,
    impedance_steady_state,
    moving_average_lag,
    second_order_metrics,
    simulate_1d,
    simulate_planar,
    step_metrics,
)
from gradelib.slip import RimSlipDetector, SlipDetector, TaxelArray, slip_benchmark_episodes, slip_episode
# ---------------------------------------------------------------- issue 18: bad input, runaway work
import time  # noqa: E402
from gradelib import control, slip  # noqa: E402
from gradelib.validation import MAX_STEPS  # noqa: E402

DT = 1e-4


@pytest.mark.parametrize("M_d, B_d, K_d, k_e", [(1.0, 20.0, 500.0, 5000.0), (1.0, 60.0, 500.0, 5000.0), (2.0, 100.0, 1000.0, 2000.0), (0.5, 30.0, 200.0, 20000.0)])
def test_impedance_step_against_theory(M_d, B_d, K_d, k_e):
    wall = Wall(0.0, k_e)
    x_d = 0.01
    run = simulate_1d(ImpedanceController(M_d, B_d, K_d, m=3.0), wall, x_d, T=2.0, dt=DT, m=3.0)
    theory = second_order_metrics(M_d, B_d, K_d + k_e)
    f_ss = K_d * k_e / (K_d + k_e) * x_d
    assert run["f"][-1] == pytest.approx(f_ss, rel=1e-3)
    measured = step_metrics(run["t"], run["x"], y_final=K_d * x_d / (K_d + k_e))
    assert measured["overshoot"] == pytest.approx(theory["overshoot"], abs=0.01)
    assert measured["settling"] == pytest.approx(theory["settling_2pct"], rel=0.2)  # 4/(zeta w_n) is an envelope bound
    # damped frequency from zero crossings of x - x_ss
    y = run["x"] - K_d * x_d / (K_d + k_e)
    crossings = run["t"][1:][np.diff(np.sign(y)) != 0]
    if len(crossings) >= 3:
        period = 2 * np.mean(np.diff(crossings[:3]))
        assert 2 * np.pi / period == pytest.approx(theory["wd"], rel=0.02)


def test_poles_and_damping_ratio_closed_form():
    r = second_order_metrics(2.0, 40.0, 800.0)
    assert r["wn"] == pytest.approx(20.0) and r["zeta"] == pytest.approx(0.5)
    np.testing.assert_allclose(sorted(r["poles"].imag), [-20 * np.sqrt(0.75), 20 * np.sqrt(0.75)])
    np.testing.assert_allclose(r["poles"].real, [-10.0, -10.0])
    assert r["overshoot"] == pytest.approx(np.exp(-0.5 * np.pi / np.sqrt(0.75)))


def test_free_space_impedance_is_a_spring_to_x_d():
    run = simulate_1d(ImpedanceController(1.0, 40.0, 400.0, m=2.0), Wall(1.0, 5000.0), 0.05, T=1.5, dt=DT, m=2.0, x0=0.0)
    assert run["x"][-1] == pytest.approx(0.05, abs=1e-5) and np.all(run["f"] == 0)


def test_admittance_reaches_the_same_steady_force():
    run = simulate_1d(AdmittanceController(1.0, 60.0, 500.0, m=3.0), Wall(0.0, 5000.0), 0.01, T=1.5, dt=DT, m=3.0)
    assert run["f"][-1] == pytest.approx(500 * 5000 / 5500 * 0.01, rel=1e-3)


def _windup_run(anti_windup):
    pid = PIDForceController(kp=0.5, ki=40.0, kd=0.001, u_max=20.0, anti_windup=anti_windup)
    target = lambda t: 30.0 if 0.3 <= t < 0.8 else 10.0  # 30 N is beyond u_max  # noqa: E731
    run = simulate_1d(pid, Wall(0.0, 5000.0, 50.0), target, T=1.6, dt=DT, m=1.0, x0=0.0)
    integral = np.array([h[1] for h in pid.history])
    after = run["t"] >= 0.8
    settled = np.flatnonzero(after & (np.abs(run["f"] - 10.0) > 0.5))
    recovery = (run["t"][settled[-1]] - 0.8) if settled.size else 0.0
    return run, integral, recovery


def test_anti_windup_bounds_the_integrator_and_speeds_recovery():
    run_aw, integ_aw, rec_aw = _windup_run(True)
    run_no, integ_no, rec_no = _windup_run(False)
    assert run_aw["f"][int(0.29 / DT)] == pytest.approx(10.0, abs=0.05)  # tracks before saturation
    assert run_aw["f"][int(0.79 / DT)] == pytest.approx(20.0, abs=0.1)  # saturated at u_max
    assert integ_aw.max() < 0.5 * integ_no.max()
    assert rec_aw < 0.5 * rec_no


def test_hybrid_wiping_tracks_motion_and_force():
    f_d = 5.0
    ref = lambda t: (np.array([0.2 * t, 0.0]), np.array([0.2, 0.0]), f_d)  # noqa: E731
    run = simulate_planar(HybridController(m=1.0), ref, T=2.0, dt=DT, m=1.0, mu_table=0.2, p0=(0.0, 0.0))
    late = run["t"] > 1.0
    assert np.abs(run["f_normal"][late] - f_d).max() < 0.05 * f_d
    # the PD position loop lags by the friction it must overcome: mu f_d / (m kp) = 2.5 mm
    lag = 0.2 * run["t"][late] - run["p"][late, 0]
    np.testing.assert_allclose(lag, 0.2 * f_d / (1.0 * 400.0), rtol=0.05)


@pytest.mark.parametrize("call, match", [
    (lambda: ImpedanceController(0.0, 1.0, 1.0, 1.0), "M_d must be positive"),
    (lambda: PIDForceController(1.0, 1.0, u_max=0.0), "u_max must be positive"),
    (lambda: simulate_1d(ImpedanceController(1, 1, 1, 1), Wall(), 0.0, dt=-1.0), "dt must be positive"),
    (lambda: TaxelArray(1), "n must be at least 2"),
    (lambda: SlipDetector(-0.1), "mu_est must be positive"),
    (lambda: RimSlipDetector(sigma=0.0), "sigma must be positive"),
    (lambda: RimSlipDetector(sigma=0.05, hold=0), "hold must be at least 1"),
    (lambda: RimSlipDetector(0.05).detect(np.zeros(25), np.zeros(25)), "normal and shear must be non-empty arrays"),
    (lambda: slip_benchmark_episodes(2, quiet="flat"), "quiet must be one of 'ramp', 'hold'"),
    (lambda: ImpedanceController(1, 1, 1, 1, force_window=0), "force_window must be at least 1"),
    (lambda: moving_average_lag(0, 1e-3), "n must be at least 1"),
    (lambda: impedance_steady_state(0.0, 1.0, 0.01), "K_d must be positive"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# ---------------------------------------------------------------- issue 13: rest point, force filter, slip rates
def test_impedance_rest_point_stops_short_of_x_d_by_f_over_K_d():
    """Closed form K_d (x_d - x) = k_e (x - x_e) = f against the simulation: the robot stops 9.09 mm
    short of a set point 10 mm into a 5000 N/m wall, not "near x_d"."""
    run = simulate_1d(ImpedanceController(1.0, 60.0, 500.0, m=3.0), Wall(0.0, 5000.0), 0.01, T=1.0, dt=DT, m=3.0)
    rest = impedance_steady_state(500.0, 5000.0, 0.01)
    assert run["x"][-1] == pytest.approx(rest["x_ss"], abs=1e-7)
    assert run["f"][-1] == pytest.approx(rest["f_ss"], rel=1e-4)
    assert rest["offset"] == pytest.approx(run["f"][-1] / 500.0, rel=1e-4) == pytest.approx(0.01 - run["x"][-1], rel=1e-4)
    assert 0.01 - run["x"][-1] > 9e-3  # 91% of the way short: nowhere near x_d
    for K_d, k_e, x_d, x_e in [(300.0, 500.0, 0.004, 0.001), (2000.0, 1000.0, 0.02, 0.0)]:
        r = impedance_steady_state(K_d, k_e, x_d, x_e)
        assert K_d * (x_d - r["x_ss"]) == pytest.approx(k_e * (r["x_ss"] - x_e)) == pytest.approx(r["f_ss"])
    assert impedance_steady_state(500.0, 5000.0, -0.01)["f_ss"] == 0.0  # set point outside the wall


def test_moving_average_lag_and_what_it_does_to_impedance_control():
    dt, n = 1e-3, 10
    t = np.arange(200) * dt
    ramp = 3.0 * t
    avg = np.convolve(ramp, np.ones(n) / n)[: len(t)]
    # on the ramp (after the buffer fills) the average equals the ramp delayed by (n - 1) dt / 2
    np.testing.assert_allclose(avg[n:], 3.0 * (t[n:] - moving_average_lag(n, dt)), atol=1e-12)
    wall = Wall(0.0, 20000.0)
    plain = simulate_1d(ImpedanceController(1.0, 60.0, 500.0, m=3.0), wall, 0.01, T=1.0, dt=dt, m=3.0)
    averaged = simulate_1d(ImpedanceController(1.0, 60.0, 500.0, m=3.0, force_window=n), wall, 0.01, T=1.0, dt=dt, m=3.0)
    x_ss = impedance_steady_state(500.0, 20000.0, 0.01)["x_ss"]
    over_plain = step_metrics(plain["t"], plain["x"], y_final=x_ss)["overshoot"]
    over_avg = step_metrics(averaged["t"], averaged["x"], y_final=x_ss)["overshoot"]
    assert over_plain == pytest.approx(second_order_metrics(1.0, 60.0, 20500.0)["overshoot"], abs=0.01)
    assert over_avg > 0.9 > 1.5 * over_plain  # the lag nearly doubles the overshoot (0.94 vs 0.52)


@pytest.mark.parametrize("call, match", [
    (lambda: simulate_1d(ImpedanceController(1, 1, 1, 1), Wall(), 0.0, T=1.0, dt=1e-12), r"T / dt asks for 1e\+12 steps"),
    (lambda: simulate_1d(ImpedanceController(1, 1, 1, 1), Wall(), 0.0, T=1.0, dt=0.0), "dt must be positive"),
    (lambda: simulate_1d(ImpedanceController(1, 1, 1, 1), Wall(), 0.0, T=np.inf), "T must be finite"),
    (lambda: slip_episode(TaxelArray(5), 0.5, 1.0, 5.0, dt=1e-9), "T / dt .* asks for"),
    (lambda: slip_episode(TaxelArray(5), 0.5, 1.0, 5.0, dt=0.0), "dt must be positive"),
    (lambda: control.simulate_planar(lambda *a: np.zeros(2), lambda t: (np.zeros(2), np.zeros(2), 1.0), dt=1e-10),
     "T / dt asks for"),
])
def test_runaway_runs_are_refused_before_they_start(call, match):
    start = time.perf_counter()
    with pytest.raises(ValueError, match=match):
        call()
    assert time.perf_counter() - start < 5.0  # refused up front (it used to hang or allocate TiB)


def test_work_bound_is_the_shared_limit():
    """Just under the limit the size check passes (the run itself is not started here)."""
    assert control._n_steps(1.0, 1.0 / MAX_STEPS) == MAX_STEPS
    with pytest.raises(ValueError, match="more than the limit"):
        control._n_steps(1.0, 1.0 / (2 * MAX_STEPS))


@pytest.mark.parametrize("dt", [0.0, -1e-3, np.nan, "0.001", None])
def test_controllers_refuse_a_bad_step(dt):
    """PIDForceController(...)(..., dt=0) was a ZeroDivisionError; every controller names dt."""
    for ctrl, args in ((PIDForceController(1.0, 1.0), (0.0, 0.0, 0.0, 1.0, 2.0)),
                       (control.AdmittanceController(1.0, 1.0, 1.0, 1.0), (0.0, 0.0, 0.0, 1.0, 0.01)),
                       (control.HybridController(1.0), (0.0, np.zeros(2), np.zeros(2), np.zeros(2), (np.zeros(2), np.zeros(2), 1.0)))):
        with pytest.raises((ValueError, TypeError), match="dt must"):
            ctrl(*args, dt)


def test_pid_step_with_numpy_scalars_equals_the_float_step():
    a, b = PIDForceController(2.0, 5.0, kd=0.1), PIDForceController(np.float32(2.0), np.int64(5), kd=np.float64(0.1))
    for k in range(5):
        assert a(k * 1e-3, 0, 0, 0.5 * k, 2.0, 1e-3) == pytest.approx(b(k * 1e-3, 0, 0, 0.5 * k, 2.0, np.float32(1e-3)), rel=1e-6)


@pytest.mark.parametrize("t, y, kwargs, exc, match", [
    ([], [], {}, ValueError, "at least two samples"),
    ([0.0, 1.0], [0.0, 1.0, 2.0], {}, ValueError, "t and y must have the same length"),
    ([0.0, 1.0], [1.0, 1.0], {}, ValueError, "y_final must differ"),
    ([0.0, 1.0], [0.0, np.nan], {}, ValueError, "y must be finite"),
    ([0.0, 1.0], [0.0, 1.0], {"band": 0.0}, ValueError, "band must be positive"),
    ([[0.0, 1.0]], [[0.0, 1.0]], {}, ValueError, r"t must have shape \(n,\)"),
    ("ab", [0.0, 1.0], {}, TypeError, "t must be numeric"),
])
def test_step_metrics_bad_input(t, y, kwargs, exc, match):
    """step_metrics([], []) was an IndexError."""
    with pytest.raises(exc, match=match):
        step_metrics(t, y, **kwargs)


def test_step_metrics_closed_form_on_a_sampled_second_order_step():
    r = control.second_order_metrics(1.0, 2.0, 100.0)
    t = np.linspace(0.0, 3.0, 30001)
    wd, s = r["wd"], r["zeta"] * r["wn"]
    y = 1 - np.exp(-s * t) * (np.cos(wd * t) + s / wd * np.sin(wd * t))
    m = step_metrics(t, y, y_final=1.0)
    assert m["overshoot"] == pytest.approx(r["overshoot"], rel=1e-4)


@pytest.mark.parametrize("call, exc, match", [
    (lambda: Wall(k_e=-1.0), ValueError, "k_e must be non-negative"),
    (lambda: Wall(x_e="0"), TypeError, "x_e must be numeric"),
    (lambda: ImpedanceController(1, 1, 1, 1, force_window=2.5), TypeError, "force_window must be an integer"),
    (lambda: ImpedanceController(1, 1, 1, True), TypeError, "m must be numbers"),
    (lambda: PIDForceController(1.0, 1.0, anti_windup="yes"), TypeError, "anti_windup must be True or False"),
    (lambda: PIDForceController(1.0, 1.0, u_max=np.nan), ValueError, "u_max must be finite"),
    (lambda: PIDForceController(1j, 1.0), TypeError, "kp must be real"),
    (lambda: control.HybridController(1.0, S=(1.0, 0.0, 0.0)), ValueError, r"S must have shape \(2,\)"),
    (lambda: control.HybridController(1.0, kp=-1.0), ValueError, "kp must be non-negative"),
    (lambda: TaxelArray(5.0), TypeError, "n must be an integer"),
    (lambda: TaxelArray(10**4), ValueError, "n must be at most 100"),
    (lambda: slip_episode("pad", 0.5, 1.0, 5.0), TypeError, "pad must be a TaxelArray"),
    (lambda: slip_episode(TaxelArray(5), 0.5, -1.0, 5.0), ValueError, "load_rate must be non-negative"),
    (lambda: slip_episode(TaxelArray(5), 0.5, 1.0, 5.0, controller=3), TypeError, "controller must be callable"),
    (lambda: simulate_1d("ctrl", Wall(), 0.0), TypeError, "controller must be callable"),
    (lambda: simulate_1d(ImpedanceController(1, 1, 1, 1), 0.0, 0.0), TypeError, "wall must be a Wall"),
    (lambda: simulate_1d(ImpedanceController(1, 1, 1, 1), Wall(), None), TypeError, "target must be numeric"),
    (lambda: simulate_1d(ImpedanceController(1, 1, 1, 1), Wall(), 0.0, noise=-0.1), ValueError, "noise must be non-negative"),
    (lambda: simulate_1d(ImpedanceController(1, 1, 1, 1), Wall(), 0.0, seed=-1), ValueError, "seed must be at least 0"),
    (lambda: SlipDetector(0.5, frac=1.5), ValueError, "frac must be a probability"),
    (lambda: SlipDetector(0.5).detect(np.zeros((3, 4)), np.zeros((3, 5))), ValueError, "normal and shear must be"),
    (lambda: SlipDetector(0.5).first_alarm([0.0], np.zeros((3, 4)), np.zeros((3, 4))), ValueError, "t must have one time per reading"),
    (lambda: slip_benchmark_episodes(0), ValueError, "n must be at least 1"),
    (lambda: slip_benchmark_episodes(2, rates=(6.0, 2.0)), ValueError, "rates must be"),
    (lambda: slip_benchmark_episodes(2, peaks=(0.8, 1.2)), ValueError, "peaks must be"),
    (lambda: slip.evaluate_slip_detector(SlipDetector(0.5), {"slipping": []}), ValueError, "episodes has no entry"),
    (lambda: slip.evaluate_slip_detector("detector", {}), TypeError, "detector must be a slip detector"),
    (lambda: slip.grip_force_controller(object()), TypeError, "detector must be a slip detector"),
    (lambda: slip.grip_force_controller(SlipDetector(0.5), margin=0.0), ValueError, "margin must be positive"),
])
def test_constructors_and_helpers_name_the_bad_argument(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


# ----------------------------------------------------------------------------- extreme magnitudes (issue 28)
def _old_second_order_metrics(M, B, K):
    """second_order_metrics as it was before issue 28 (the lessons' numbers)."""
    poles = np.roots([M, B, K])
    wn = np.sqrt(K / M)
    zeta = B / (2 * np.sqrt(M * K))
    overshoot = float(np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2))) if zeta < 1 else 0.0
    if zeta <= 0:
        settling = np.inf
    elif zeta < 1:
        settling = 4.0 / (zeta * wn)
    else:
        settling = 4.0 / float(np.min(np.abs(poles.real)))
    return {"poles": poles, "wn": wn, "zeta": zeta, "overshoot": overshoot, "settling_2pct": settling,
            "wd": wn * np.sqrt(max(0.0, 1 - zeta**2))}


@pytest.mark.parametrize("M, B, K", [(1.0, 60.0, 1500.0), (1.0, 60.0, 5500.0), (1.0, 60.0, 20500.0), (1.0, 2.0, 100.0),
                                     (1.0, 0.0, 4.0), (2.0, 9.0, 1.0), (1.0, 2.0, 1.0), (1.0, 1e8, 1.0)])
def test_second_order_metrics_of_ordinary_systems_are_the_old_formulas_bit_for_bit(M, B, K):
    new, old = second_order_metrics(M, B, K), _old_second_order_metrics(M, B, K)
    for key in old:
        assert np.array_equal(new[key], old[key]) and type(new[key]) is type(old[key]), key


def test_second_order_metrics_heavily_overdamped():
    """(0.01, 1e300, 0.09) was a ZeroDivisionError: np.roots gave the slow pole -K/B = -9e-302 as 0."""
    r = second_order_metrics(M=0.01, B=1e300, K=0.09)
    # B^2 >> 4 M K: the poles are -B/M and -K/B to within M K / B^2 = 9e-604 (relative)
    assert r["poles"][0] == pytest.approx(-1e302, rel=1e-15) and r["poles"][1] == pytest.approx(-9e-302, rel=1e-15)
    assert r["settling_2pct"] == pytest.approx(4 / 9e-302, rel=1e-15)
    assert r["zeta"] == pytest.approx(1e300 / 0.06, rel=1e-15) and r["wn"] == 3.0 and r["wd"] == 0.0 and r["overshoot"] == 0.0
    # underdamped with K / M out of range (np.roots raised LinAlgError): every value scales exactly
    r, ref = second_order_metrics(1e-300, 1.0, 1e300), second_order_metrics(1.0, 1.0, 1.0)
    assert r["wn"] == pytest.approx(1e300) and r["zeta"] == pytest.approx(ref["zeta"]) and r["overshoot"] == pytest.approx(ref["overshoot"])
    assert r["settling_2pct"] == pytest.approx(ref["settling_2pct"] * 1e-300) and np.allclose(r["poles"] / 1e300, ref["poles"])
    # M K overflowed to inf, so zeta was 0 (wrong, and finite)
    assert second_order_metrics(1e200, 1e200, 1e200)["zeta"] == pytest.approx(0.5)


def test_second_order_metrics_stable_forms_agree_with_np_roots():
    """The overflow-free path against np.roots and the closed forms, where both are valid."""
    from gradelib.control import _second_order_wide

    rng = np.random.default_rng(0)
    for M, B, K in 10 ** rng.uniform(-6, 6, (300, 3)):
        wide, ref = _second_order_wide(M, B, K), _old_second_order_metrics(M, B, K)
        assert np.allclose(np.sort_complex(wide["poles"]), np.sort_complex(np.roots([M, B, K])), rtol=1e-9, atol=0)
        for key in ("wn", "zeta", "settling_2pct"):
            assert wide[key] == pytest.approx(ref[key], rel=1e-9), key


@pytest.mark.parametrize("M, B, K, what", [(1e-10, 1e300, 1.0, "fast pole"), (1e300, 1e-300, 1e-300, "settling"),
                                           (5e-324, 1.0, 5e-324, "damping ratio"), (5e-324, 0.0, 1e300, "natural frequency")])
def test_second_order_metrics_that_overflow_say_so(M, B, K, what):
    with pytest.raises(ValueError, match=rf"{what}.* overflows float64 \(M = .*, B = .*, K = .*\)"):
        second_order_metrics(M, B, K)


def test_pid_with_tiny_gains_is_finite_and_has_no_windup():
    """kp = kd = 5e-324 gave [5e-324, nan]: the default T_t = sqrt(T_i kd / kp) underflowed to 0 (T_i kd = 0),
    and the back-calculation divided 0 by ki T_t = 0. Now T_t = sqrt(kd / ki) = 2.2e-162 < dt, so it tracks in one step."""
    tiny = PIDForceController(kp=5e-324, ki=1.0, kd=5e-324, u_max=0.5)
    assert tiny.T_t == pytest.approx(np.sqrt(5e-324), rel=1e-15)
    f_d = np.r_[np.ones(700), -np.ones(700)]
    u = np.array([tiny(k * 1e-3, 0.0, 0.0, 0.0, f_d[k], 1e-3) for k in range(1400)])
    assert np.isfinite(u).all() and u[0] == 5e-324 and u[1] == pytest.approx(1e-3)
    # the pure integrator ki * sum(e) dt until it saturates at 0.5 (step 500), held there, and no windup:
    # the output falls the step the error turns negative
    pure = np.minimum(np.cumsum(np.r_[0.0, f_d[:-1]]) * 1e-3, 0.5)
    assert np.allclose(u[:700], pure[:700], atol=1e-12)
    assert u[700] == pytest.approx(0.5) and u[701] == pytest.approx(0.499) and u[-1] == pytest.approx(-0.199)
    wound = PIDForceController(kp=5e-324, ki=1.0, kd=5e-324, u_max=0.5, anti_windup=False)
    w = np.array([wound(k * 1e-3, 0.0, 0.0, 0.0, f_d[k], 1e-3) for k in range(1400)])
    assert np.isfinite(w).all() and w[850] == 0.5 and u[850] == pytest.approx(0.35)  # without: the integral (0.7 at


def test_pid_tracking_time_constant_shorter_than_the_step_does_not_diverge():
    """The explicit back-calculation step overshoots for T_t < dt and diverged (to inf, then NaN) for T_t < dt / 2."""
    pid = PIDForceController(kp=0.0, ki=10.0, u_max=1.0, T_t=1e-6)
    u = [pid(k * 1e-3, 0.0, 0.0, 0.0, 1.0, 1e-3) for k in range(300)]
    assert np.isfinite(u).all() and max(u) == 1.0 and pid.integral == pytest.approx(0.1 + 1e-3)


def test_pid_command_that_overflows_says_so():
    pid = PIDForceController(kp=1e300, ki=0.0, kd=1e300, tau_d=1e-3)
    pid(0.0, 0.0, 0.0, 0.0, 1.0, 1e-3)
    with pytest.raises(ValueError, match=r"PID command u overflows float64 \(kp = 1e\+300"):
        pid(1e-3, 0.0, 0.0, -1e10, 1.0, 1e-3)


def _exact(x):
    from fractions import Fraction

    return Fraction(float(x))


def test_admittance_with_huge_mass_overflows_clearly_and_a_representable_command_is_exact():
    """K_d = 1e12 and m = 1e300 returned inf: u = m (kp (xr - x) + kv (vr - v)) = 1e300 x 4.4e9 does not fit."""
    with pytest.raises(ValueError, match=r"admittance command u overflows float64 \(M_d = 1, .*m = 1e\+300"):
        AdmittanceController(1.0, 1.0, 1e12, 1e300)(0.0, 0.0, 0.0, 1.0, 0.01, 1e-3)
    # kv (vr - v) = 1e303 x 1e7 overflowed, m = 1e-300 brings u back to about 1e10: now the exact value
    ctrl = AdmittanceController(1.0, 0.0, 1e12, 1e-300, kp=1e300, kv=1e303)
    u = ctrl(0.0, 0.0, 0.0, 1.0, 0.01, 1e-3)
    F = _exact
    ar = (-F(1.0) - F(1e12) * (F(0.0) - F(0.01))) / F(1.0)
    vr = F(float(ar * F(1e-3)))  # the state is stored as floats
    xr = F(float(vr * F(1e-3)))
    assert ctrl.vr == float(vr) and ctrl.xr == float(xr)
    assert u == pytest.approx(float(F(1e-300) * (F(1e300) * xr + F(1e303) * vr) + 1), rel=1e-14)


def test_impedance_command_recomputed_when_an_intermediate_overflows():
    ctrl = ImpedanceController(1e-300, 0.0, 1e10, 1e-300)  # a_ref = K_d (x_d - x) / M_d = 1e308 (x 10): inf
    F = _exact
    assert ctrl(0.0, 0.0, 0.0, 0.0, 10.0, 1e-3) == pytest.approx(float(F(1e-300) * F(1e10) * 10 / F(1e-300)), rel=1e-14)
    with pytest.raises(ValueError, match="impedance command u overflows float64"):
        ImpedanceController(1.0, 0.0, 1e300, 1e300)(0.0, 0.0, 0.0, 0.0, 1.0, 1e-3)


def test_hybrid_controller_ignores_the_unselected_axis_that_overflows():
    """S = (1, 0) with m = 1e300 and a fast normal velocity: S @ u_pos computed 0 * inf = NaN for the force axis."""
    ref = (np.array([0.01, 0.0]), np.zeros(2), 1.0)
    ctrl = HybridController(1e300)
    u = ctrl(0.0, np.zeros(2), np.array([0.0, 1e10]), np.array([0.0, 1.0]), ref, 1e-3)
    assert u[0] == pytest.approx(1e300 * 400.0 * 0.01, rel=1e-15)
    assert u[1] == pytest.approx(-(1.0 + 0.5 * 0.0 + 20.0 * 0.0) - 40.0 * 1e10, rel=1e-15)
    with pytest.raises(ValueError, match=r"hybrid command u\[0\] overflows float64 \(m = 1e\+300, kp = 1e\+300"):
        HybridController(1e300, kp=1e300)(0.0, np.zeros(2), np.zeros(2), np.zeros(2), ref, 1e-3)


def test_simulate_planar_with_huge_masses_is_finite_or_says_what_overflows():
    ref = lambda t: (np.array([0.01, 0.0]), np.zeros(2), 1.0)  # noqa: E731
    heavy = simulate_planar(HybridController(1e300), ref, T=0.01, dt=1e-3, m=1e300, mu_table=0.0)
    light = simulate_planar(HybridController(1.0), ref, T=0.01, dt=1e-3, m=1.0, mu_table=0.0)
    assert all(np.isfinite(v).all() for v in heavy.values())
    assert np.allclose(heavy["p"][:, 0], light["p"][:, 0], rtol=1e-12)  # m cancels along x: u_pos = m (...)
    with pytest.raises(ValueError, match=r"table's normal force overflows float64 \(k_e = 1e\+308"):
        simulate_planar(HybridController(1.0), ref, T=0.01, dt=1e-3, k_e=1e308, p0=(0.0, -1e10))
    with pytest.raises(ValueError, match="controller must return a finite command"):
        simulate_planar(lambda *a: np.array([np.nan, 0.0]), ref, T=0.01, dt=1e-3)


def _chapter_impedance(M_d, B_d, K_d, m, reading, solve):
    """The chapter's target M_d (0 - xdd) + D_d (0 - v) + K_d (x_d - x) = F for a fixed set point, solved for
    xdd with ``solve`` (+1: the chapter's code; -1: the algebra), ``F`` read as the force on the wall (the
    sensor's f, the standard form) or on the robot (-f); the plant's force cancelled, u = m xdd + f."""
    def law(t, x, v, f_meas, x_d, dt):
        F = f_meas if reading == "wall" else -f_meas
        return m * solve * (F - B_d * (0.0 - v) - K_d * (x_d - x)) / M_d + f_meas
    return law


def test_the_chapter_target_read_as_the_force_on_the_wall_is_the_impedance_law():
    """Lesson 09 section 1: solved with -, the chapter's target with F = f is ImpedanceController, step for step."""
    wall = Wall(0.0, 5000.0)
    ours = simulate_1d(ImpedanceController(1.0, 60.0, 500.0, m=3.0), wall, 0.01, T=0.5, dt=1e-3, m=3.0)
    chapter = simulate_1d(_chapter_impedance(1.0, 60.0, 500.0, 3.0, "wall", -1), wall, 0.01, T=0.5, dt=1e-3, m=3.0)
    assert np.allclose(chapter["x"], ours["x"], rtol=0, atol=1e-12) and abs(ours["x"][-1] - 0.01 / 11) < 1e-7


@pytest.mark.parametrize("reading, solve, poles", [
    ("wall", +1, [-50.0, 110.0]),                  # the chapter's code, standard reading
    ("robot", +1, [30.0 - 60.0j, 30.0 + 60.0j]),   # the chapter's code, F read as the force on the robot
    ("robot", -1, [-103.5, 43.5]),                 # the target itself reinterpreted: lesson 09 cell 6's poles
    ("wall", -1, [-30.0 - 67.8j, -30.0 + 67.8j]),  # the standard form: the lesson's law (zeta 0.40)
])
def test_poles_of_the_chapter_equations_under_both_readings(reading, solve, poles):
    """Lesson 09's pole table from the simulated closed loop: regress the acceleration the chapter's controller
    produces on (x, v, 1) over the steps in contact (wall 1 m behind the start), and take the roots."""
    m = 3.0
    run = simulate_1d(_chapter_impedance(1.0, 60.0, 500.0, m, reading, solve), Wall(-1.0, 5000.0), 0.01,
                      T=0.05, dt=1e-4, m=m, x0=0.0, v0=0.1)
    acc = np.diff(run["v"]) / 1e-4  # semi-implicit Euler: v_{k+1} = v_k + xdd(x_k, v_k) dt exactly
    touching = run["x"][:-1] > -1.0  # in contact: the linear closed loop
    assert touching.sum() > 100
    A = np.c_[run["x"][:-1], run["v"][:-1], np.ones(len(acc))][touching]
    (alpha, beta, _), *_ = np.linalg.lstsq(A, acc[touching], rcond=None)
    found = np.sort_complex(np.roots([1.0, -beta, -alpha]))
    assert np.allclose(found, np.sort_complex(np.array(poles, complex)), atol=0.06)
    if max(np.real(poles)) > 0:
        free = simulate_1d(_chapter_impedance(1.0, 60.0, 500.0, m, reading, solve), Wall(0.0, 5000.0), 0.01, T=0.5,
                           m=m, x0=-0.02)
        assert np.abs(free["x"]).max() > 0.05  # lesson 09 cell 4: it runs away from x_d (under either reading)

