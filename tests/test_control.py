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
    SlipDetector,
    TaxelArray,
    Wall,
    grip_force_controller,
    second_order_metrics,
    simulate_1d,
    simulate_planar,
    slip_episode,
    step_metrics,
)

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


def test_slip_detector_warns_before_gross_slip_without_false_alarms():
    pad, det = TaxelArray(5), SlipDetector(mu_est=0.5)
    leads, false = [], 0
    for seed in range(12):
        rate = np.random.default_rng(seed).uniform(2, 6)
        ep = slip_episode(pad, 0.5, rate, N0=5.0, seed=seed)
        alarm = det.first_alarm(ep["t"], ep["normal"], ep["shear"])
        assert ep["onset"] is not None and alarm is not None
        leads.append(ep["onset"] - alarm)
        quiet = slip_episode(pad, 0.5, 0.5, N0=5.0, seed=100 + seed)  # load stays below half the limit
        false += det.first_alarm(quiet["t"], quiet["normal"], quiet["shear"]) is not None
    assert min(leads) > 0 and false == 0


def test_grip_reaction_prevents_gross_slip():
    pad = TaxelArray(5)
    free = slip_episode(pad, 0.5, 4.0, N0=5.0, seed=1)
    held = slip_episode(pad, 0.5, 4.0, N0=5.0, seed=1, controller=grip_force_controller(SlipDetector(0.5)))
    assert free["onset"] is not None and held["onset"] is None
    assert held["N"][-1] > held["L"][-1] / 0.5


@pytest.mark.parametrize("call, match", [
    (lambda: ImpedanceController(0.0, 1.0, 1.0, 1.0), "M_d must be a positive"),
    (lambda: PIDForceController(1.0, 1.0, u_max=0.0), "u_max must be positive"),
    (lambda: simulate_1d(ImpedanceController(1, 1, 1, 1), Wall(), 0.0, dt=-1.0), "dt must be a positive"),
    (lambda: TaxelArray(1), "n must be an integer >= 2"),
    (lambda: SlipDetector(-0.1), "mu_est must be a positive"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()
