"""gradelib.slip: slip detectors warn before gross slip, measured on the benchmark's episodes; the grip reaction."""

import numpy as np
import pytest

from gradelib.slip import (
    RimSlipDetector,
    SlipDetector,
    TaxelArray,
    evaluate_slip_detector,
    grip_force_controller,
    slip_benchmark_episodes,
    slip_episode,
)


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


def test_vectorised_slip_episode_equals_the_stepwise_one():
    pad = TaxelArray(5)
    fast = slip_episode(pad, 0.5, 3.0, N0=5.0, seed=4)
    loop = slip_episode(pad, 0.5, 3.0, N0=5.0, seed=4, controller=lambda t, n, s, N: N)
    for key in ("t", "N", "L", "shear", "normal"):
        np.testing.assert_allclose(fast[key], loop[key], atol=1e-12)
    assert fast["onset"] == loop["onset"] == pytest.approx(2.5 / 3.0, abs=1e-3)
    capped = slip_episode(pad, 0.5, 3.0, N0=5.0, seed=4, L_max=2.0)
    assert capped["L"].max() == 2.0 and capped["onset"] is None


def test_rim_detector_online_equals_offline_and_measures_mu():
    pad = TaxelArray(5)
    for mu in (0.5, 0.8):
        ep = slip_episode(pad, mu, 2.0 * mu * 5.0, N0=5.0, seed=11)  # gross slip at 0.5 s
        det = RimSlipDetector(sigma=0.05)
        offline = det.detect(ep["normal"], ep["shear"])
        det.reset()
        online = np.array([det.update(n, s) for n, s in zip(ep["normal"], ep["shear"])])
        np.testing.assert_array_equal(online, offline)
        # the rim slips from 54% of mu N on: after that its shear/pressure ratio is mu itself
        st = det.statistics(ep["normal"], ep["shear"])
        late = (ep["L"] > 0.8 * mu * 5.0) & (ep["L"] < mu * 5.0)
        assert np.nanmedian(st["mu_hat"][late]) == pytest.approx(mu, rel=0.05)
        alarm = det.first_alarm(ep["t"], ep["normal"], ep["shear"])
        assert alarm is not None and alarm < ep["onset"]


def _rates(det, eps):
    r = evaluate_slip_detector(det, eps)
    return r["warned"], r["false_alarms"], r


def test_fixed_threshold_detector_fails_the_near_limit_benchmark():
    """Seed 0 of lesson 09: load ramps to 80-90% of mu N (never slipping) and ramps to gross slip."""
    eps = slip_benchmark_episodes(40, seed=0)
    warned, false, r = _rates(SlipDetector(0.5), eps)
    assert warned == 40 and false == 23  # mu known: every slip warned, but 23/40 false alarms
    assert r["alarm_load"].min() < 0.75 and r["alarm_load"].max() > 0.95  # fires anywhere from 69% to 98%
    warned_hi, false_hi, _ = _rates(SlipDetector(0.6), eps)  # mu overestimated by 20%
    assert warned_hi == 6 and false_hi == 0  # late or silent in 34/40
    warned_lo, false_lo, _ = _rates(SlipDetector(0.4), eps)  # underestimated by 20%
    assert false_lo == 40


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rim_detector_meets_the_benchmark_without_knowing_mu(seed):
    """At most 5% false alarms on episodes up to 90% of mu N, at least 95% warned before gross slip,
    for any mu_est (the detector uses none). Seed 0 is the lesson's set; 1 and 2 were not used to tune it."""
    eps = slip_benchmark_episodes(40, seed=seed)
    warned, false, r = _rates(RimSlipDetector(sigma=0.05), eps)
    assert warned >= 38 and false <= 2, (warned, false)
    if seed == 0:
        assert (warned, false) == (40, 1)
        lo, hi = r["false_alarm_ci"]
        assert hi < 0.15 and r["warning_ci"][0] > 0.9


def test_rim_detector_holding_near_the_limit_is_limited_by_sensor_noise():
    """Load held at 80-90% of mu N for up to 1.6 s: the spec is missed at the lesson's noise and met at a quarter of it."""
    counts = []
    for noise in (0.01, 0.0025):
        eps = slip_benchmark_episodes(40, seed=0, quiet="hold", noise=noise)
        warned, false, _ = _rates(RimSlipDetector(sigma=noise * 5.0), eps)
        counts.append((warned, false))
    assert counts[0][0] == 40 and counts[0][1] == 9
    assert counts[1] == (40, 0)


def test_grip_reaction_with_the_rim_detector_prevents_gross_slip():
    pad = TaxelArray(5)
    det = RimSlipDetector(sigma=0.05)
    held = slip_episode(pad, 0.5, 4.0, N0=5.0, seed=1, controller=grip_force_controller(det))
    assert held["onset"] is None and held["N"][-1] > held["L"][-1] / 0.5
    assert det.friction_estimate() == pytest.approx(0.5, rel=0.1)

