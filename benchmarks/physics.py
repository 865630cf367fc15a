"""Physics net vs baseline: training time, validation error against the floors, mu recovery,
extrapolation to an unseen incline angle; the clamped law vs the unclamped law with a hinge on
held clips (``physics.hinge_loss``); and the same on the real Physics 101 labels.

Clamp vs hinge (synthetic, seeds 0, 1, 2, same recipe otherwise): validation batch L2 of the
clamped prediction ``max(0, a)`` over the noise floor, the 30-degree error, and after every epoch
the number of sliding 10-degree training clips predicted as held (``mu > tan 10 deg``), which the
clamped law gives no gradient (``physics.mu_gradients``).

Baseline: ``gradelib.physics.build_baseline_model`` (the same trunk and inputs, no law). Floors
(batch L2 error per 32 clips): the label-noise floor ``sigma sqrt(32 f)`` (synthetic), the best
constant per (object, angle), per (material, angle) and per angle (fitted on the training clips).
Real labels (surface 1): the shipped ``data/phys101_ramp_accelerations.log``.

Speed (issue 17): seconds per training epoch of the image CNN (physics net, lesson 05's recipe:
592 training clips, batches of 32, validation on 128 clips each epoch) with TensorFlow's oneDNN
kernels off (the baseline: the course's setting before, ``TF_ENABLE_ONEDNN_OPTS=0``) and on
(``gradelib.physics`` now), each in a fresh process (the setting is read at import), alternated,
wall and CPU time, the median over epochs after the first (which traces the graph). The ratio
off / on is measured in one run; absolute times depend on the load, which is recorded.

Non-negative variant: warm-started from the trained net (``physics.nonneg_copy``, 5 epochs) against
training it from scratch (60 epochs, the baseline). ``real_label_runs``: one step per call of the
compiled training function (baseline) against a whole epoch per call (``steps_per_execution``).

Physics net vs baseline on the same model seeds (issue 27): the baseline gets theta through a hidden
layer (before, theta entered only its output layer, additively, and at 30 degrees it barely responded to
the angle); both nets from seeds 0, 1 and 2, the 30-degree errors compared paired over the seeds
(``stats.paired_comparison``), and the per-material least-squares line in theta as a reference without
a network (``phys101.linear_predictions``).

    python benchmarks/physics.py               # full run (minutes), results/physics.{json,md}
    python benchmarks/physics.py --baselines   # retrain only the synthetic baselines into the recorded results
    python benchmarks/physics.py --smoke       # seconds
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

from gradelib import phys101, physics  # noqa: E402
from gradelib.shipped_data import data_file  # noqa: E402

BASELINE = ("build_baseline_model (same trunk and inputs, theta through a 32-unit hidden layer, direct acceleration "
            "output), trained without gradient clipping, its better setting (the physics net clips at norm 1)")
REAL_LOG = data_file("phys101_ramp_accelerations.log")


def fit(build, train, val, epochs, **kwargs):
    """Build and train; returns ``(model, history, {"wall": s/epoch, "cpu": CPU s/epoch})`` (the whole
    fit over ``epochs``, its first, graph-tracing epoch and any callbacks included)."""
    model = build()
    start, cpu = time.perf_counter(), time.process_time()
    history = physics.train(model, train, val, epochs=epochs, verbose=0, **kwargs)
    return model, history, {"wall": (time.perf_counter() - start) / epochs, "cpu": (time.process_time() - cpu) / epochs}


def dead_sliding(model, clips) -> int:
    """Sliding clips (label != 0) that the model predicts as held: ``mu >= tan theta``."""
    mu = physics.layer_outputs(model, clips, ("mu",))["mu"].ravel()
    return int(np.sum(mu >= np.tan(clips.theta)))


def dead_counter(clips):
    """A Keras callback recording :func:`dead_sliding` at the start and after every epoch."""
    keras, _ = physics._keras()

    class Counter(keras.callbacks.Callback):
        counts = []

        def on_train_begin(self, logs=None):
            self.counts = [dead_sliding(self.model, clips)]

        def on_epoch_end(self, epoch, logs=None):
            self.counts.append(dead_sliding(self.model, clips))

    return Counter()


def clamp_vs_hinge(train, val, held, floor, epochs, seeds):
    """Both training losses from the same initialisation per seed; clamped predictions scored."""
    sliding10 = train.subset(np.flatnonzero((train.angle_deg() == 10) & (train.accel != 0)))
    out = {"sliding_10deg_training_clips": len(sliding10), "noise_floor": floor, "runs": {}}
    fitted = {}
    for name, static, loss_fn in (("clamped", True, None), ("hinge", False, physics.hinge_loss)):
        for seed in seeds:
            counter = dead_counter(sliding10)
            model, history, seconds = fit(lambda: physics.build_model(seed=seed, static=static), train, val, epochs,
                                          seed=seed, loss_fn=loss_fn, callbacks=[counter])
            fitted[f"{name}/seed{seed}"] = (model, history, seconds)
            val_err = physics.batch_l2(val.accel, physics.predict(model, val, clamp=True))
            out["runs"][f"{name}/seed{seed}"] = {
                "val_batch_l2": val_err, "over_noise_floor": val_err / floor,
                "unseen_30deg_batch_l2": physics.batch_l2(held.accel, physics.predict(model, held, clamp=True)),
                "epochs_to_1.5x_noise_floor_val_loss": epochs_to(history, 1.5 * floor),
                "dead_sliding_10deg_per_epoch": list(counter.counts),
            }
    return out, fitted


def validation_scores(phys, base, train, val) -> dict:
    """Batch L2 error on the validation clips of both networks and of the constant predictors."""
    scores = {"physics": physics.batch_l2(val.accel, physics.predict(phys, val)),
              "baseline": physics.batch_l2(val.accel, physics.predict(base, val))}
    for name, by in (("best_constant_per_object", "object"), ("best_constant_per_material", "material"), ("mean_per_angle", "angle")):
        scores[name] = physics.batch_l2(val.accel, phys101.constant_predictions(train, val, by))
    return scores


def epochs_to(history, target):
    hits = [i + 1 for i, v in enumerate(history["val_loss"]) if v <= target]
    return hits[0] if hits else None


PAIRED_SEEDS = (0, 1, 2)
"""Model seeds of the paired physics-net vs baseline comparison (issue 27): the seeds of the clamped
runs of :func:`clamp_vs_hinge`. Three seeds show how far the ratio moves with the seed; a sign test
over three cannot reach p < 0.25 (3 of 3: 2 / 2^3), so excluding chance is left to lesson 05's
paired comparison over the 15 materials within one run."""


def paired_seeds(train, val, held, epochs, physics_runs, baselines):
    """Physics net and baseline from the same model seeds: validation and 30-degree batch L2 per seed,
    and the paired comparison of the 30-degree errors over the seeds (``stats.paired_comparison``,
    geometric mean of the per-seed ratios baseline / physics, sign and Wilcoxon tests).

    ``physics_runs``: seed -> the clamped run's scores (:func:`clamp_vs_hinge`, the same recipe);
    ``baselines``: seed -> (trained baseline, seconds per epoch), trained here when missing. The
    reference: the per-material least-squares line in theta (``phys101.linear_predictions``)."""
    from gradelib import stats

    seeds = sorted(physics_runs)
    runs = {"physics": {}, "baseline": {}}
    for seed in seeds:
        if seed in baselines:
            base, cost = baselines[seed]
        else:
            base, _, cost = fit(lambda: physics.build_baseline_model(seed=seed), train, val, epochs, seed=seed, clipnorm=None)
        runs["physics"][str(seed)] = {k: physics_runs[seed][k] for k in ("val_batch_l2", "unseen_30deg_batch_l2")}
        runs["baseline"][str(seed)] = {"val_batch_l2": physics.batch_l2(val.accel, physics.predict(base, val)),
                                       "unseen_30deg_batch_l2": physics.batch_l2(held.accel, physics.predict(base, held)),
                                       "seconds_per_epoch": cost}
    e = {name: np.array([runs[name][str(s)]["unseen_30deg_batch_l2"] for s in seeds]) for name in runs}
    c = stats.paired_comparison(e["baseline"], e["physics"], statistic="geomean")
    return {"seeds": seeds, "runs": runs,
            "ratio_30deg_baseline_over_physics": {"geomean": c["ratio"], "ci95": list(c["ci"]),
                                                  "per_seed": (e["baseline"] / e["physics"]).tolist()},
            "sign_test": {k: c["sign"][k] for k in ("n", "new_better", "baseline_better", "ties", "p")},
            "wilcoxon_p": c["wilcoxon"]["p"],
            "linear_per_material_30deg_batch_l2": physics.batch_l2(held.accel, phys101.linear_predictions(train, held, "material"))}


def clamped_runs(comparison) -> dict:
    """seed -> the clamped run's scores, from :func:`clamp_vs_hinge`'s output."""
    return {int(k.split("seed")[1]): r for k, r in comparison["runs"].items() if k.startswith("clamped/")}


def run_synthetic(epochs, smoke):
    data, held = phys101.default_datasets()
    train, val = phys101.homework_split(data)
    if smoke:
        train, val, held = train.subset(np.arange(64)), val.subset(np.arange(64)), held.subset(np.arange(32))
    floor = phys101.noise_floor(val, data.info["noise"])
    # the physics net (seed 0) is the clamped run of the comparison; seeds 1 and 2: how much of the result is luck
    comparison, fitted = clamp_vs_hinge(train, val, held, floor, epochs, (0,) if smoke else PAIRED_SEEDS)
    phys, h_phys, t_phys = fitted["clamped/seed0"]  # its time per epoch includes the callback (one predict of 118 clips)
    base, h_base, t_base = fit(physics.build_baseline_model, train, val, epochs, clipnorm=None)  # its better setting
    # the baseline before issue 27: theta only in the output layer, additively
    additive, _, t_additive = fit(lambda: physics.build_baseline_model(hidden_units=0), train, val, epochs, clipnorm=None)
    paired = paired_seeds(train, val, held, epochs, clamped_runs(comparison), {0: (base, t_base)})
    nonneg = nonneg_variant(phys, train, val, epochs, 1 if smoke else 5)
    seeds = {seed: comparison["runs"][f"clamped/seed{seed}"]["over_noise_floor"] for seed in (1, 2) if f"clamped/seed{seed}" in fitted}
    learned = physics.learned_mu_per_material(phys, data)
    e_phys = physics.batch_l2(held.accel, physics.predict(phys, held))
    e_base = physics.batch_l2(held.accel, physics.predict(base, held))
    target = 1.5 * floor
    return {
        "epochs": epochs,
        "seconds_per_epoch": {"physics": t_phys, "baseline": t_base},
        "epochs_to_1.5x_noise_floor": {"physics": epochs_to(h_phys, target), "baseline": epochs_to(h_base, target)},
        "val_batch_l2": {**validation_scores(phys, base, train, val), "noise_floor": floor},
        "mu_abs_error_per_material": np.abs(learned - data.info["mu"]).round(4).tolist(),
        "unseen_30deg_batch_l2": {"physics": e_phys, "baseline": e_base, "ratio_baseline_over_physics": e_base / e_phys},
        "baseline_additive_theta": {"hidden_units": 0, "seconds_per_epoch": t_additive,
                                    "val_batch_l2": physics.batch_l2(val.accel, physics.predict(additive, val)),
                                    "unseen_30deg_batch_l2": physics.batch_l2(held.accel, physics.predict(additive, held))},
        "paired_seeds": paired,
        "physics_over_floor_other_seeds": seeds,
        "clamped_vs_hinge": comparison,
        "nonneg_variant": nonneg,
    }


def nonneg_variant(phys, train, val, epochs, warm_epochs):
    """The non-negative variant two ways: warm-started from the trained net (``physics.nonneg_copy``:
    mu_i clipped to >= 0, then ``warm_epochs`` at 1e-3, lesson 05 now) and from scratch (``epochs``,
    lesson 05 before, the baseline of this comparison). Validation batch L2 and CPU seconds of each."""
    out = {}
    start = time.process_time()
    warm = physics.nonneg_copy(phys)
    projected = physics.batch_l2(val.accel, physics.predict(warm, val))
    physics.train(warm, train, val, epochs=warm_epochs, learning_rate=1e-3, verbose=0)
    out["warm_start"] = {"epochs": warm_epochs, "cpu_seconds": time.process_time() - start, "val_after_clip": projected,
                         "val_batch_l2": physics.batch_l2(val.accel, physics.predict(warm, val)),
                         "mu_min": float(warm.get_layer("mu").get_weights()[0].min())}
    start = time.process_time()
    scratch = physics.build_model(nonneg_mu=True)
    physics.train(scratch, train, val, epochs=epochs, verbose=0)
    out["from_scratch"] = {"epochs": epochs, "cpu_seconds": time.process_time() - start,
                           "val_batch_l2": physics.batch_l2(val.accel, physics.predict(scratch, val)),
                           "mu_min": float(scratch.get_layer("mu").get_weights()[0].min())}
    return out


def real_runs_speed(epochs, smoke):
    """One run of ``physics.real_label_runs``'s object model (split 0, seed 0) with one optimizer step
    per call of the compiled training function (the baseline, lesson 05 before) and a whole epoch per
    call (``steps_per_execution``, lesson 05 now): CPU seconds and whether the weights are identical."""
    data = phys101.real_label_dataset(REAL_LOG, surface=1)
    train, _ = phys101.homework_split(data)
    if smoke:
        train = train.subset(np.arange(64))
    steps = physics._steps_per_epoch(len(train), 32)
    out, weights = {}, {}
    for name, spe in (("one_step_per_call", 1), ("one_epoch_per_call", steps)):
        model = physics.build_object_model(int(np.max(data.object)) + 1, g_init=physics.g_scale_guess(data), seed=0)
        start = time.process_time()
        physics.train(model, train, None, epochs=epochs, learning_rate=0.03, verbose=0, steps_per_execution=spe)
        out[name] = {"steps_per_execution": spe, "cpu_seconds": time.process_time() - start}
        weights[name] = model.get_weights()
    out["identical_weights"] = all(np.array_equal(a, b) for a, b in zip(*weights.values()))
    out["ratio_cpu"] = out["one_step_per_call"]["cpu_seconds"] / out["one_epoch_per_call"]["cpu_seconds"]
    out["epochs"] = epochs
    return out


def run_real(epochs, smoke):
    data = phys101.real_label_dataset(REAL_LOG, surface=1)
    train, val = phys101.homework_split(data)
    if smoke:
        train, val = train.subset(np.arange(64)), val.subset(np.arange(64))
    g0 = float(np.percentile(data.accel[data.angle_deg() == 20], 95) / np.sin(np.deg2rad(20)))
    phys, _, t_phys = fit(lambda: physics.build_model(g_init=g0), train, val, epochs)
    base, _, t_base = fit(physics.build_baseline_model, train, val, epochs, clipnorm=None)
    return {
        "clips": len(data), "g_init": g0, "g_learned": float(phys.get_layer("a").get_weights()[0]),
        "seconds_per_epoch": {"physics": t_phys, "baseline": t_base},
        "val_batch_l2": validation_scores(phys, base, train, val),
        "in_sample_floors": phys101.constant_floors(data, data),
        "homework_target": "validation loss below 5 per batch of 32 (pixels/frame^2)",
    }


def epoch_probe(epochs: int, clips: int, validate: bool = True) -> dict:
    """Wall and CPU seconds of each training epoch of the physics net (run in a fresh process); with
    ``validate`` the epoch includes scoring the validation clips (Keras calls ``on_epoch_end`` after it)."""
    keras, _ = physics._keras()
    data, _ = phys101.default_datasets()
    train, val = phys101.homework_split(data)
    train = train.subset(np.arange(min(clips, len(train))))

    class Clock(keras.callbacks.Callback):
        wall, cpu = [], []

        def on_epoch_begin(self, epoch, logs=None):
            self.t = (time.perf_counter(), time.process_time())

        def on_epoch_end(self, epoch, logs=None):
            self.wall.append(time.perf_counter() - self.t[0])
            self.cpu.append(time.process_time() - self.t[1])

    clock = Clock()
    physics.train(physics.build_model(), train, val if validate else None, epochs=epochs, verbose=0, callbacks=[clock])
    return {"onednn": os.environ.get("TF_ENABLE_ONEDNN_OPTS"), "validate": validate, "wall": clock.wall, "cpu": clock.cpu}


def speed(epochs: int, clips: int, repeats: int) -> dict:
    """Per-epoch seconds with oneDNN off (baseline) and on, each epoch validated, and with oneDNN on
    without the per-epoch validation (what ``train(validation_freq=epochs)`` would save), alternating
    fresh processes."""
    runs = {"off": [], "on": [], "on_no_validation": []}
    for _ in range(repeats):
        for name, flag, validate in (("off", "0", 1), ("on", "1", 1), ("on_no_validation", "1", 0)):
            env = {**os.environ, "TF_ENABLE_ONEDNN_OPTS": flag}
            out = subprocess.run([sys.executable, __file__, "--epoch-probe", str(epochs), str(clips), str(validate)], env=env,
                                 capture_output=True, text=True, check=True)
            runs[name].append(json.loads(out.stdout.strip().splitlines()[-1]))
    med = {name: {kind: float(np.median([t for r in rs for t in r[kind][1:]])) for kind in ("wall", "cpu")} for name, rs in runs.items()}
    return {"epochs_per_probe": epochs, "training_clips": clips, "repeats": repeats, "median_seconds_per_epoch": med,
            "ratio_off_over_on": {kind: med["off"][kind] / med["on"][kind] for kind in ("wall", "cpu")},
            "ratio_validated_over_not": {kind: med["on"][kind] / med["on_no_validation"][kind] for kind in ("wall", "cpu")},
            "runs": runs}


def load_note(before, after) -> dict:
    cpus = os.cpu_count() or 1
    return {"loadavg_1min_before": before, "loadavg_1min_after": after, "cpus": cpus,
            "loaded": max(before, after) > 0.5 * cpus}


def rerun_baselines(epochs, smoke, load_before) -> dict:
    """Retrain only the synthetic baseline networks (``build_baseline_model``, seeds :data:`PAIRED_SEEDS`) and update the recorded results (``results/physics.json``, or its smoke copy) in place: the physics
    nets' numbers stay those of the full run (same code). The baseline it replaces (theta only in the output
    layer) is kept as ``baseline_additive_theta``. Issue 27: the baseline now gets theta through a hidden layer."""
    import datetime

    path = Path(__file__).resolve().parent / "results" / ("physics.smoke.json" if smoke else "physics.json")
    results = json.loads(path.read_text())
    results.pop("machine", None)
    s, r = results["synthetic"], results["real_labels_surface_1"]
    data, held = phys101.default_datasets()
    train, val = phys101.homework_split(data)
    if smoke:
        train, val, held = train.subset(np.arange(64)), val.subset(np.arange(64)), held.subset(np.arange(32))
    if "baseline_additive_theta" not in s:
        s["baseline_additive_theta"] = {"hidden_units": 0, "seconds_per_epoch": s["seconds_per_epoch"]["baseline"],
                                        "val_batch_l2": s["val_batch_l2"]["baseline"],
                                        "unseen_30deg_batch_l2": s["unseen_30deg_batch_l2"]["baseline"],
                                        "recorded": "by the full run before issue 27 (commit 39793ff's code)",
                                        "real_labels_val_batch_l2": r["val_batch_l2"]["baseline"]}
    base, h_base, t_base = fit(physics.build_baseline_model, train, val, epochs, clipnorm=None)
    s["seconds_per_epoch"]["baseline"] = t_base
    s["val_batch_l2"]["baseline"] = physics.batch_l2(val.accel, physics.predict(base, val))
    e_base = physics.batch_l2(held.accel, physics.predict(base, held))
    s["unseen_30deg_batch_l2"].update(baseline=e_base, ratio_baseline_over_physics=e_base / s["unseen_30deg_batch_l2"]["physics"])
    s["epochs_to_1.5x_noise_floor"]["baseline"] = epochs_to(h_base, 1.5 * s["val_batch_l2"]["noise_floor"])
    s["paired_seeds"] = paired_seeds(train, val, held, epochs, clamped_runs(s["clamped_vs_hinge"]), {0: (base, t_base)})
    r["baseline_architecture"] = "the earlier baseline (hidden_units=0): not retrained on the real labels by the baselines rerun"
    results["baseline"] = BASELINE
    results.setdefault("reruns", {})["baselines (issue 27)"] = {
        "note": "Only the synthetic baselines retrained (theta through a hidden layer), seeds "
                f"{', '.join(map(str, PAIRED_SEEDS))}; the real-label baseline is still the earlier one (theta only in the output "
                "layer); everything else is the full run's.",
        "date": datetime.date.today().isoformat(), "load": load_note(load_before, os.getloadavg()[0])}
    return results


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true")
    parser.add_argument("--baselines", action="store_true",
                        help="rerun only the synthetic baseline networks (seeds 0-2) into the existing results")
    parser.add_argument("--epoch-probe", nargs=3, type=int, metavar=("EPOCHS", "CLIPS", "VALIDATE"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.epoch_probe:
        epochs, clips, validate = args.epoch_probe
        print(json.dumps(epoch_probe(epochs, clips, bool(validate))))
        return
    load_before = os.getloadavg()[0]
    epochs = 1 if args.smoke else 60
    if args.baselines:
        results = rerun_baselines(epochs, args.smoke, load_before)
    else:
        results = {"baseline": BASELINE, "speed": speed(2, 64, 1) if args.smoke else speed(6, 592, 2)}
        results["synthetic"] = run_synthetic(epochs, args.smoke)
        results["real_labels_surface_1"] = run_real(epochs, args.smoke)
        results["real_label_runs_speed"] = real_runs_speed(2 if args.smoke else 40, args.smoke)
        results["load"] = load_note(load_before, os.getloadavg()[0])
    markdown = report(results, epochs)
    path = write_results("physics", results, args.smoke, markdown)
    print(markdown)
    print(f"written: {path}")


def _seconds(t) -> str:
    """'wall x, CPU y' of a seconds-per-epoch record (older runs recorded the wall time only, a float)."""
    return f"{t:.2f} wall" if isinstance(t, float) else f"{t['wall']:.2f} wall, {t['cpu']:.2f} CPU"


def report(results, epochs) -> str:
    """The markdown summary of a results dict."""
    s = results["synthetic"]
    v, u = s["val_batch_l2"], s["unseen_30deg_batch_l2"]
    sp, ld = results["speed"], results["load"]
    med, ratio = sp["median_seconds_per_epoch"], sp["ratio_off_over_on"]
    lines = [f"# Physics net benchmark ({epochs} epochs, 2 cores)", "",
             f"Machine {'LOADED' if ld['loaded'] else 'idle'}: 1-minute load average {ld['loadavg_1min_before']:.1f} at the start, "
             f"{ld['loadavg_1min_after']:.1f} at the end, {ld['cpus']} CPUs (ratios measured in one run hold under load, absolute times do not).", "",
             f"## Speed: seconds per training epoch (physics net, {sp['training_clips']} clips, batches of 32)", "",
             "| TensorFlow kernels | wall s/epoch | CPU s/epoch |", "|---|---|---|",
             f"| oneDNN off (baseline, the course's setting before) | {med['off']['wall']:.2f} | {med['off']['cpu']:.2f} |",
             f"| oneDNN on (gradelib.physics now) | {med['on']['wall']:.2f} | {med['on']['cpu']:.2f} |",
             f"| ratio off / on | {ratio['wall']:.2f}x | {ratio['cpu']:.2f}x |",
             f"| oneDNN on, no per-epoch validation | {med['on_no_validation']['wall']:.2f} | "
             f"{med['on_no_validation']['cpu']:.2f} |",
             f"| ratio validated / not | {sp['ratio_validated_over_not']['wall']:.2f}x | {sp['ratio_validated_over_not']['cpu']:.2f}x |", "",
             f"Medians over epochs 2-{sp['epochs_per_probe']} of {sp['repeats']} alternating fresh processes per setting "
             "(every epoch also scores the validation clips, except in the last setting).", "",
             f"Baseline (accuracy): {BASELINE}.", "",
             "| data | physics | baseline | per object | per material | per angle | noise floor |", "|---|---|---|---|---|---|---|",
             f"| synthetic, validation | {v['physics']:.3f} | {v['baseline']:.3f} | {v['best_constant_per_object']:.3f} | "
             f"{v['best_constant_per_material']:.3f} | {v['mean_per_angle']:.3f} | {v['noise_floor']:.3f} |"]
    if "real_labels_surface_1" in results:
        r = results["real_labels_surface_1"]["val_batch_l2"]
        earlier = " (earlier baseline)" if "baseline_architecture" in results["real_labels_surface_1"] else ""
        lines.append(f"| real labels, surface 1, validation | {r['physics']:.3f} | {r['baseline']:.3f}{earlier} | {r['best_constant_per_object']:.3f} | "
                     f"{r['best_constant_per_material']:.3f} | {r['mean_per_angle']:.3f} | -- |")
    lines += ["", f"Unseen 30 degrees (synthetic): physics {u['physics']:.3f}, baseline {u['baseline']:.3f}, "
              f"ratio {u['ratio_baseline_over_physics']:.1f}x. Physics net / noise floor: {v['physics'] / v['noise_floor']:.2f}x.",
              f"Seconds per epoch over the whole {epochs}-epoch fit (first epoch and, for the physics net, the dead-clip callback included; "
              f"see the reruns below for the load of each): physics {_seconds(s['seconds_per_epoch']['physics'])}; "
              f"baseline {_seconds(s['seconds_per_epoch']['baseline'])}; "
              f"epochs to 1.5x the noise floor: {s['epochs_to_1.5x_noise_floor']}.",
              f"mu recovery error per material: median {np.median(s['mu_abs_error_per_material']):.3f}, worst {max(s['mu_abs_error_per_material']):.3f}.",
              "Physics net / noise floor from seeds 1 and 2 (same recipe): "
              + (", ".join(f"{k}: {x:.2f}x" for k, x in s["physics_over_floor_other_seeds"].items()) or "not run (smoke)") + "."]
    ad, ps = s["baseline_additive_theta"], s["paired_seeds"]
    rr, sg = ps["ratio_30deg_baseline_over_physics"], ps["sign_test"]
    lines += ["", "## Physics net vs baseline on the same model seeds (synthetic, 30 degrees)", "",
              "The baseline gets theta through a hidden layer (build_baseline_model(hidden_units=32)). Before (hidden_units=0, "
              f"theta only in the output layer, additively), seed 0: validation {ad['val_batch_l2']:.3f}, 30 degrees "
              f"{ad['unseen_30deg_batch_l2']:.3f}. Per-material least-squares line in theta (phys101.linear_predictions, no "
              f"network): 30 degrees {ps['linear_per_material_30deg_batch_l2']:.3f}.", "",
              "| seed | physics validation | baseline validation | physics 30 deg | baseline 30 deg | ratio |", "|---|---|---|---|---|---|"]
    for k in map(str, ps["seeds"]):
        ph, ba = ps["runs"]["physics"][k], ps["runs"]["baseline"][k]
        lines.append(f"| {k} | {ph['val_batch_l2']:.3f} | {ba['val_batch_l2']:.3f} | {ph['unseen_30deg_batch_l2']:.3f} | "
                     f"{ba['unseen_30deg_batch_l2']:.3f} | {ba['unseen_30deg_batch_l2'] / ph['unseen_30deg_batch_l2']:.1f}x |")
    lines += ["", f"Ratio baseline / physics at 30 degrees over {len(ps['seeds'])} seeds (geometric mean of the per-seed ratios, "
              f"paired bootstrap 95% interval, stats.paired_comparison): {rr['geomean']:.1f}x [{rr['ci95'][0]:.1f}, {rr['ci95'][1]:.1f}]; "
              f"physics net better on {sg['new_better']} of {sg['n']} seeds (sign test p = {sg['p']:.3f}, Wilcoxon p = {ps['wilcoxon_p']:.3f})."]
    c = s["clamped_vs_hinge"]
    lines += ["", "## Clamped law vs unclamped law with a hinge on held clips (synthetic)", "",
              f"Same initialisation per seed; validation error of the clamped prediction max(0, a); noise floor {c['noise_floor']:.3f}. "
              f"'Dead': of the {c['sliding_10deg_training_clips']} sliding 10-degree training clips, those predicted as held "
              "(mu >= tan 10 deg), which get no gradient through the clamp. 'Epochs to 1.5x' reads each run's own val_loss "
              "(the hinge loss is never below the clamped error of the same predictions).", "",
              "| loss | seed | validation | / noise floor | 30 degrees | epochs to 1.5x | dead at start, after 1, 5, 10, 20 epochs, at end |",
              "|---|---|---|---|---|---|---|"]
    for key, run in c["runs"].items():
        name, seed = key.split("/")
        d = run["dead_sliding_10deg_per_epoch"]
        marks = ", ".join(str(d[i]) for i in (0, 1, 5, 10, 20) if i < len(d)) + f", {d[-1]}"
        lines.append(f"| {name} | {seed[4:]} | {run['val_batch_l2']:.3f} | {run['over_noise_floor']:.2f}x | "
                     f"{run['unseen_30deg_batch_l2']:.3f} | {run['epochs_to_1.5x_noise_floor_val_loss']} | {marks} |")
    nn = s["nonneg_variant"]
    w, sc = nn["warm_start"], nn["from_scratch"]
    lines += ["", "## Non-negative variant (nonneg_mu=True): warm start vs from scratch (synthetic)", "",
              "| recipe | epochs | validation | min mu_i | CPU s |", "|---|---|---|---|---|",
              f"| from scratch (baseline, lesson 05 before) | {sc['epochs']} | {sc['val_batch_l2']:.3f} | {sc['mu_min']:.3f} | {sc['cpu_seconds']:.1f} |",
              f"| warm start from the trained net, mu_i clipped to >= 0, Adam 1e-3 (lesson 05 now) | {w['epochs']} | {w['val_batch_l2']:.3f} "
              f"| {w['mu_min']:.3f} | {w['cpu_seconds']:.1f} |", "",
              f"Right after the clip, before training: validation {w['val_after_clip']:.3f}. CPU ratio scratch / warm: "
              f"{sc['cpu_seconds'] / w['cpu_seconds']:.1f}x."]
    rs = results["real_label_runs_speed"]
    lines += ["", f"## real_label_runs: one object-model run ({rs['epochs']} epochs, real labels, split 0, seed 0)", "",
              f"One optimizer step per call of Keras's compiled training function (baseline, lesson 05 before): "
              f"{rs['one_step_per_call']['cpu_seconds']:.2f} CPU s; a whole epoch per call (steps_per_execution="
              f"{rs['one_epoch_per_call']['steps_per_execution']}, lesson 05 now): {rs['one_epoch_per_call']['cpu_seconds']:.2f} CPU s; "
              f"ratio {rs['ratio_cpu']:.2f}x; bit-identical weights: {rs['identical_weights']}."]
    real = results["real_labels_surface_1"]
    f = real["in_sample_floors"]
    lines += ["", f"Real labels (pixels/frame^2, surface 1, {real['clips']} clips): in-sample floors per batch of 32, best constant "
              f"per angle {f['angle']:.2f}, per material {f['material']:.2f}, per object {f['object']:.2f}; the homework's "
              "'validation loss below 5' is in these units, not comparable with the synthetic m/s^2 numbers."]
    for what, rerun in results.get("reruns", {}).items():
        lines += ["", f"## Rerun: {what}", "", f"{rerun['note']} On {rerun['date']}; machine {'LOADED' if rerun['load']['loaded'] else 'idle'}: "
                  f"1-minute load average {rerun['load']['loadavg_1min_before']:.1f} at the start, {rerun['load']['loadavg_1min_after']:.1f} at the end "
                  "(its seconds per epoch are not comparable with the physics net's, measured in the full run)."]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
