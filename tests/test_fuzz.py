"""The fuzz suite (issue 18): every public function of every gradelib module, fed a careful user's mistakes.

Each row of ``CASES`` is one public callable with a spec per argument (``Num``, ``Int``, ``Arr``, ...).
A spec knows how to draw a VALID value and which BAD values to try. Three tests run over the table:

* ``test_bad_argument``: for every (function, argument) and every canonical bad value of its kind
  (NaN, inf, None, strings, complex, bools for numbers or ints, empty, ragged, wrong shapes,
  negative friction, zero steps, malformed files), the call must raise ``ValueError``/``TypeError``
  (or the case's documented exception) whose message names the argument, within ``TIME_LIMIT``;
* ``test_random_bad_input``: hypothesis draws valid arguments and corrupts one of them at random
  (a NaN or inf at a random place, a random out-of-range value);
* ``test_random_valid_input``: hypothesis draws valid arguments; the result must be finite (every
  number in it) and, where the row says so, of the documented shape.

Extreme magnitudes (issue 28) are rows of their own, tagged ``+huge`` (``+pid``, ``+open``): every argument drawn
from about -1e300..1e300 (or tiny to huge), valid values only, and the answer must be finite or the documented
``ValueError`` whose message matches the row's ``answer_text`` ("overflows float64"); the row's ``examples`` (the
reported defects) are tried first, every run.

Adding a function is one row. ``test_every_public_name_is_fuzzed_or_skipped`` (strict) fails when a module's
``__all__`` gains a callable that is neither a row nor listed in ``SKIP`` with its reason (exception classes and
constants are exempt: nothing to call). The hand-written refusals at the end (the calls users reported, one per
public ``sim`` callable, moved here from the sim tests: one bad-input suite) name the argument too.
``test_dataset_malformed_files`` damages a copy of a tiny dataset (built once,
synchronously) in ``tmp_path`` (truncated shards, missing keys, UTF-16, manifests without keys or of the wrong
types, damaged logs): each reader must raise a ``ValueError`` naming the damaged file.

Expensive calls (training, bisections, studies, dataset builds) are rows with ``weight=0``: bad input only, so a
refusal costs microseconds and only an accepted bad value does real work. ``grasp_dataset.build_dataset`` runs with
``dask.distributed.LocalCluster`` patched to raise (``guard=_NoCluster``): a bad value that is not refused before
a cluster would start is reported as ``ClusterStarted``. TensorFlow is imported before the clock of the first
physics/gqcnn call starts; models are tiny and untrained (one per session).
Defects found in modules owned by other engineers are ``xfail(strict=True)`` rows in ``KNOWN``: the
suite stays green and flips to a failure when they are fixed (then delete the entry).

Profiles: ``ci`` (default; derandomized, no shrinking, the whole file in about 40 s of CPU) and ``nightly`` (many
more examples, shrinking): ``HYPOTHESIS_PROFILE=nightly pytest tests/test_fuzz.py``. The number of inputs tried
is written to ``build/fuzz-count.txt`` (and printed by the last test).
"""

from __future__ import annotations

import contextlib
import importlib
import math
import os
import re
import signal
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.filterwarnings("ignore")  # the modules' warnings on bad input are not the subject here
TIME_LIMIT = 10.0  # seconds per call (a refusal takes microseconds; valid calls here are small)

settings.register_profile("ci", max_examples=6, derandomize=True, deadline=None, database=None,
                          suppress_health_check=list(HealthCheck), print_blob=False,
                          phases=[Phase.explicit, Phase.reuse, Phase.generate])  # no shrinking: the known defects' xfails stay cheap
settings.register_profile("nightly", max_examples=200, derandomize=False, deadline=None,
                          suppress_health_check=list(HealthCheck))
PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "ci")
if PROFILE not in ("ci", "nightly"):
    PROFILE = "ci"
BASE = settings.get_profile(PROFILE)

COUNT = {"inputs": 0, "bad": 0, "valid": 0}


# ============================================================================ argument specs
COMMON_BAD = [None, "1.0", b"1", 1 + 2j, object()]


@dataclass
class Num:
    """A real scalar. ``kind``: real, positive, nonneg (friction, noise), prob."""

    lo: float = -2.0
    hi: float = 2.0
    kind: str = "real"
    fuzz: bool = True
    optional: bool = False  # None is valid (a default that means "none")
    vector_ok: bool = False  # arrays are valid too (per-contact coefficients, vectorised formulas)

    def valid(self):
        lo = max(self.lo, min(1e-3, self.hi / 2)) if self.kind == "positive" else (max(self.lo, 0.0) if self.kind in ("nonneg", "prob") else self.lo)
        hi = min(self.hi, 1.0) if self.kind == "prob" else self.hi
        return st.floats(lo, hi, allow_nan=False, allow_infinity=False)

    def bad(self):
        out = [x for x in COMMON_BAD if not (self.optional and x is None)] + [True, np.bool_(False), np.nan, np.inf, -np.inf]
        if not self.vector_ok:
            out.append([1.0, 2.0])
        if self.kind == "positive":
            out += [0.0, -1.0, -1e-300]
        if self.kind == "nonneg":
            out += [-0.5, -1e-300]
        if self.kind == "prob":
            out += [-0.1, 1.5]
        return out

    def corrupt(self):
        extra = {"positive": st.floats(-1e300, 0.0), "nonneg": st.floats(-1e300, -1e-300), "prob": st.floats(1.0 + 1e-9, 1e300)}
        return st.one_of(st.sampled_from([np.nan, np.inf, -np.inf]), extra.get(self.kind, st.sampled_from([np.nan])))


@dataclass
class Int:
    """A count (``lo`` is the documented minimum; valid draws stay within [lo, hi])."""

    lo: int = 0
    hi: int = 5
    fuzz: bool = True

    def valid(self):
        return st.integers(self.lo, self.hi)

    def bad(self):
        return COMMON_BAD + [True, np.bool_(True), 2.5, float(max(self.lo, 1)), np.nan, self.lo - 1, [self.lo]]

    def corrupt(self):
        return st.one_of(st.integers(-10**6, self.lo - 1), st.floats(allow_nan=True).filter(lambda x: not float(x).is_integer()))


@dataclass
class Arr:
    """A real array of ``shape`` (ints, or names of dimensions shared between arguments)."""

    shape: tuple
    lo: float = -1.0
    hi: float = 1.0
    empty_ok: bool = False
    fuzz: bool = True
    nonneg: bool = False
    any_shape: bool = False  # the function takes any shape: wrong shapes are not bad values
    allow_inf: bool = False  # infinities are valid (NaN is not)

    def dims(self, sizes):
        return tuple(sizes[d] if isinstance(d, str) else d for d in self.shape)

    def valid_with(self, sizes):
        shape = self.dims(sizes)
        n = int(np.prod(shape)) if shape else 1
        return st.lists(st.floats(self.lo, self.hi, allow_nan=False), min_size=n, max_size=n).map(
            lambda xs: np.array(xs, float).reshape(shape))

    def bad_with(self, sizes):
        shape = self.dims(sizes)
        base = np.full(shape, 0.5 * (self.lo + self.hi)) if shape else np.array(0.5 * (self.lo + self.hi))
        out = COMMON_BAD + [True]
        for special in (np.nan,) if self.allow_inf else (np.nan, np.inf):
            b = base.astype(float).copy()
            b.flat[-1] = special
            out.append(b)
        out.append(base.astype(complex) + 1j)
        out.append(np.ones(shape, bool))
        out.append(np.full(shape, "x"))
        if shape and not self.any_shape:
            wrong = shape[:-1] + (shape[-1] + 1,) if not isinstance(self.shape[-1], str) else shape + (2,)
            out.append(np.zeros(wrong) + base.flat[0])
            out.append(np.zeros(shape[:-1] + (0,)) if not isinstance(self.shape[-1], str) or not self.empty_ok else np.zeros(shape + (2,)))
            if len(shape) >= 2:
                out.append([[0.1] * shape[-1], [0.1] * (shape[-1] + 1)])  # ragged
        if self.nonneg:
            out.append(-np.abs(base) - 0.5)
        return out

    def corrupt_with(self, sizes):
        shape = self.dims(sizes)
        n = int(np.prod(shape)) if shape else 1

        def put(args):
            i, value = args
            if n == 0:
                return np.array([value])
            b = np.full(shape, 0.5 * (self.lo + self.hi))
            b.flat[i % n] = value
            return b

        return st.tuples(st.integers(0, 10**6), st.sampled_from([np.nan] if self.allow_inf else [np.nan, np.inf, -np.inf])).map(put)


@dataclass
class Choice:
    options: tuple
    fuzz: bool = True

    def valid(self):
        return st.sampled_from(self.options)

    def bad(self):
        return [None, 1, "__not_an_option__", b"x"]

    def corrupt(self):
        return st.text(min_size=0, max_size=6).filter(lambda s: s not in self.options)


@dataclass
class Bool:
    fuzz: bool = True

    def valid(self):
        return st.booleans()

    def bad(self):
        return [None, 1, 0, "True", 1.0]

    def corrupt(self):
        return st.sampled_from([0, 1, "yes", "no", 2.0])


@dataclass
class Fixed:
    """A value held fixed (not fuzzed): objects, callables, fixtures. ``factory`` builds it lazily."""

    factory: object
    bad_values: list = field(default_factory=list)
    fuzz: bool = False

    def valid(self):
        return st.just(None).map(lambda _: self.factory())

    def bad(self):
        return list(self.bad_values)

    def corrupt(self):
        return st.sampled_from(self.bad_values)


def Obj(factory, *bad):
    """A fixed valid value (built by ``factory``) with explicit bad values to try (fuzzed when any)."""
    f = Fixed(factory, list(bad))
    f.fuzz = bool(bad)
    return f


def value(v):
    return Fixed(lambda: v)


@dataclass
class Built:
    """A valid object drawn by a hypothesis strategy (``strategy()``, built lazily: a controller with drawn gains).
    Not fuzzed: bad objects are the business of the row with ``Obj``."""

    strategy: object
    fuzz: bool = False

    def valid(self):
        return st.deferred(self.strategy)

    def factory(self):
        raise TypeError("a Built argument has no fixed default: rows of Built arguments have nothing to corrupt")


# ============================================================================ the table
@dataclass
class Case:
    module: str
    name: str
    args: dict
    sizes: dict = field(default_factory=dict)  # dimension name -> (min, max)
    shape: object = None  # callable(result, kwargs) -> bool, or a shape tuple with dimension names
    finite: bool = True
    raises: tuple = ()  # documented exceptions besides ValueError / TypeError
    answers: tuple = ()  # typed answers a valid input may give (documented, e.g. infeasible)
    weight: float = 1.0  # fraction of the profile's examples (expensive calls use fewer)
    method: str = None  # call a method of the object built by the function ``name`` (args: constructor)
    call_args: dict = None
    names: dict = field(default_factory=dict)  # argument -> the name its messages use (default: itself)
    guard: object = None  # a context-manager class entered around every call (dataset: no cluster may start)
    answer_text: str = None  # a regex the message of an ``answers`` exception must match (e.g. "overflows float64")
    examples: tuple = ()  # callables returning kwargs, tried before the random draws in test_random_valid_input
    tag: str = ""  # tells apart rows of one callable (``+huge``)

    @property
    def id(self):
        return f"{self.module}.{self.name}" + (f".{self.method}" if self.method else "") + (f"+{self.tag}" if self.tag else "")


def _tmp() -> Path:
    path = Path(tempfile.gettempdir()) / f"gradelib-fuzz-{os.getpid()}"
    path.mkdir(exist_ok=True)
    return path


def _bad_files(suffix):
    """Malformed files of one type: garbage bytes, empty, truncated zip, UTF-16 and Latin-1 text, missing."""
    d = _tmp()
    files = {}
    files["garbage"] = d / f"garbage{suffix}"
    files["garbage"].write_bytes(b"\x00\xff not a real file \x80\x81")
    files["empty"] = d / f"empty{suffix}"
    files["empty"].write_bytes(b"")
    z = d / f"truncated{suffix}"
    np.savez(z.with_suffix(".tmp.npz"), a=np.zeros(100))
    z.write_bytes(z.with_suffix(".tmp.npz").read_bytes()[:60])
    files["truncated"] = z
    files["keyless"] = d / f"keyless{suffix}"
    np.savez(d / "keyless.npz", a=np.zeros(3))
    files["keyless"].write_bytes((d / "keyless.npz").read_bytes())
    files["utf16"] = d / f"utf16{suffix}"
    files["utf16"].write_bytes("clip 1 2.5\n".encode("utf-16"))
    files["latin1"] = d / f"latin1{suffix}"
    files["latin1"].write_bytes("caf\xe9 \xff 2.5\n".encode("latin-1"))
    files["missing"] = d / f"does_not_exist{suffix}"
    return [str(p) for p in files.values()] + [123, None]


def _box():
    from gradelib.planning import course_objects

    if "box" not in _CACHE:
        _CACHE["box"] = course_objects()["box"]
    return _CACHE["box"]


_CACHE = {}
P2 = Arr(("n", 2))
P3 = Arr(("n", 3))
N3 = Arr(("n", 3), lo=0.2, hi=1.0)  # normals: away from zero
MU = Num(0.0, 1.0, "nonneg")
MUS = Num(0.0, 1.0, "nonneg", vector_ok=True)  # a scalar or one coefficient per contact
POS = Num(1e-3, 2.0, "positive")
X_STAR = None


def _x_star():
    from gradelib.servo import pose

    return pose((np.pi, 0, 0), (0, 0, 1.0))


def _unit_square(n=4):
    return np.array([[0.0, 1.0], [-1.0, 0.0], [0.0, -1.0], [1.0, 0.0]])[:n], np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])[:n]




def _empty_mesh():
    import trimesh

    return trimesh.Trimesh()


def _recording(nan=False):
    from gradelib.sim import Recording

    X = np.stack([np.eye(4)] * 3)
    if nan:
        X = X.copy()
        X[1, 0, 3] = np.nan
    return Recording(np.array([0.0, 0.05, 0.1]), X, X, X, X, np.full(3, 0.005), np.array([0.01, 0.05, 0.006]), {})


CASES = [
    # ------------------------------------------------------------------ geometry
    Case("geometry", "cross_matrix", {"p": P3}, {"n": (1, 4)}, shape=("n", 3, 3)),
    Case("geometry", "cross2", {"a": P2, "b": P2}, {"n": (1, 4)}, shape=("n",)),
    Case("geometry", "wrench", {"f": P3, "p": P3}, {"n": (1, 4)}, shape=("n", 6)),
    Case("geometry", "flip_torque", {"wrenches": Arr(("n", 6))}, {"n": (1, 4)}, shape=("n", 6)),
    Case("geometry", "reference_shift", {"q": Arr((3,))}, shape=(6, 6)),
    Case("geometry", "contact_frame", {"normal": N3}, {"n": (1, 4)}, shape=("n", 3, 3)),
    Case("geometry", "rotation_2d", {"theta": Num(-10, 10)}, shape=(2, 2)),
    # ------------------------------------------------------------------ validation (its own helpers)
    Case("validation", "as_positive", {"x": POS, "name": value("dt")}, names={"x": "dt"}),
    Case("validation", "as_nonnegative", {"x": MU, "name": value("mu")}, names={"x": "mu"}),
    Case("validation", "as_probability", {"x": Num(0, 1, "prob"), "name": value("level")}, names={"x": "level"}),
    Case("validation", "as_real_scalar", {"x": Num(), "name": value("x")}, names={"x": "x"}),
    Case("validation", "as_count", {"x": Int(3, 9), "name": value("num_edges"), "minimum": value(3)}, names={"x": "num_edges"}),
    Case("validation", "as_integers", {"x": Obj(lambda: np.array([0, 2, 5]), None, "ids", np.array([0.5, 1.0]), np.array([True, False]),
                                                np.array([np.nan]), np.array([1 + 1j]), np.array([6]), np.zeros((2, 2))),
                                       "name": value("arms"), "ndim": value(1), "minimum": value(0), "maximum": value(5)},
         shape=(3,), names={"x": "arms"}),
    Case("validation", "as_bool", {"x": Bool(), "name": value("soft")}, names={"x": "soft"}),
    Case("validation", "as_choice", {"x": Choice(("L1", "Linf")), "name": value("norm"), "choices": value(("L1", "Linf"))}, names={"x": "norm"}),
    Case("validation", "as_float_array", {"x": Arr(("n", 3), any_shape=True), "name": value("points")}, {"n": (1, 3)}, shape=("n", 3), names={"x": "points"}),
    Case("validation", "as_shape", {"x": Arr((3, 3)), "name": value("K"), "shape": value((3, 3))}, shape=(3, 3), names={"x": "K"}),
    Case("validation", "as_vectors", {"x": P3, "name": value("f"), "dims": value((3,))}, {"n": (1, 3)}, shape=("n", 3), names={"x": "f"}),
    Case("validation", "as_unit_vectors", {"x": N3, "name": value("normal"), "dims": value((3,))}, {"n": (1, 3)}, shape=("n", 3), names={"x": "normal"}),
    Case("validation", "as_coefficients", {"x": MU, "name": value("mu"), "shape": value((3,))}, shape=(3,), names={"x": "mu"}),
    Case("validation", "check_same_length", {"a": Arr(("n",), any_shape=True, fuzz=False),
                                             "b": Obj(lambda: np.zeros(2), np.zeros(3), np.zeros((5, 2)))}, {"n": (2, 2)}),
    Case("validation", "check_work", {"steps": Num(0, 1e6, "nonneg"), "name": value("steps")}),
    # ------------------------------------------------------------------ control
    Case("control", "Wall", {"x_e": Num(), "k_e": Num(0, 1e4, "nonneg"), "b_e": Num(0, 10, "nonneg")}),
    Case("control", "ImpedanceController", {"M_d": POS, "B_d": MU, "K_d": MU, "m": POS, "force_window": Int(1, 10)}),
    Case("control", "AdmittanceController", {"M_d": POS, "B_d": MU, "K_d": MU, "m": POS, "kp": POS, "kv": POS}),
    Case("control", "PIDForceController", {"kp": MU, "ki": MU, "kd": MU, "u_max": Obj(lambda: 10.0, 0.0, -1.0, np.nan, -np.inf, "10", None, True), "tau_d": POS, "anti_windup": Bool(), "bias": Num()}),
    Case("control", "PIDForceController", {"kp": value(1.0), "ki": value(2.0)}, method="__call__",
         call_args={"t": Num(0, 1), "x": value(0.0), "v": value(0.0), "f_meas": Num(), "f_d": Num(), "dt": Num(1e-4, 0.1, "positive")}),
    Case("control", "HybridController", {"m": POS, "kp": MU, "kv": MU, "kf": MU, "ki": MU, "bv": MU, "S": Arr((2,), 0.0, 1.0)}),
    Case("control", "moving_average_lag", {"n": Int(1, 20), "dt": POS}),
    Case("control", "simulate_1d", {"controller": Obj(lambda: _imp(), 3, "ctrl"), "wall": Obj(lambda: _wall(), 0.0, None),
                                    "target": Num(-0.01, 0.01), "T": Num(0.01, 0.05, "positive"),
                                    "dt": Num(1e-3, 5e-3, "positive"), "m": POS, "noise": Num(0, 0.1, "nonneg"), "seed": Int(0, 9)},
         shape=lambda r, kw: r["x"].shape == (int(round(kw["T"] / kw["dt"])),)),
    Case("control", "second_order_metrics", {"M": POS, "B": MU, "K": POS}, finite=False),  # settling is inf when undamped
    Case("control", "impedance_steady_state", {"K_d": POS, "k_e": POS, "x_d": Num(), "x_e": Num()}),
    Case("control", "step_metrics", {"t": Arr(("n",), 0, 1), "y": Arr(("n",), 0, 1), "band": POS}, {"n": (2, 8)}, finite=False,
         answers=(ValueError,)),  # a random y may have y[-1] == y[0] (documented refusal)
    Case("control", "simulate_planar", {"controller": Obj(lambda: _hybrid(), 3), "reference": Obj(lambda: _ref, None),
                                        "T": Num(0.01, 0.03, "positive"), "dt": Num(1e-3, 5e-3, "positive"), "m": POS,
                                        "mu_table": MU, "k_e": Num(0, 1e4, "nonneg"), "p0": Arr((2,), -0.01, 0.01), "seed": Int(0, 5)}),
    Case("slip", "TaxelArray", {"n": Int(2, 8)}),
    Case("slip", "slip_episode", {"pad": Obj(lambda: _pad(), "pad", 5), "mu": POS, "load_rate": Num(0, 5, "nonneg"),
                                     "N0": POS, "T": Num(0.01, 0.05, "positive"), "dt": Num(1e-3, 5e-3, "positive"),
                                     "noise": Num(0, 0.05, "nonneg"), "seed": Int(0, 9)}),
    Case("slip", "SlipDetector", {"mu_est": POS, "ratio": POS, "frac": Num(0, 1, "prob"), "hold": Int(1, 5)}),
    Case("slip", "SlipDetector", {"mu_est": value(0.5)}, method="detect",
         call_args={"normal": Arr(("s", "k"), 0, 1), "shear": Arr(("s", "k"), 0, 1)}, sizes={"s": (1, 5), "k": (1, 6)},
         finite=True, shape=("s",)),
    Case("slip", "RimSlipDetector", {"sigma": POS, "dt": POS, "tau_fast": POS, "tau_slow": POS, "threshold": POS,
                                        "slow_threshold": MU, "rim_fraction": POS, "z": MU, "hold": Int(1, 5)}),
    Case("slip", "RimSlipDetector", {"sigma": value(0.05)}, method="detect",
         call_args={"normal": Arr(("s", "k"), 0, 1), "shear": Arr(("s", "k"), 0, 1)}, sizes={"s": (1, 5), "k": (1, 6)}, shape=("s",)),
    Case("slip", "slip_benchmark_episodes", {"n": Int(1, 1), "seed": Int(0, 3), "mu": POS, "N0": POS,
                                                "T": Num(0.01, 0.05, "positive"), "noise": Num(0, 0.05, "nonneg"),
                                                "quiet": Choice(("ramp", "hold")), "rates": Arr((2,), 1.0, 1.0),
                                                "peaks": Arr((2,), 0.5, 0.5)}, weight=0.5),
    Case("slip", "evaluate_slip_detector", {"detector": Obj(lambda: _slip_detector(), "detector", None),
                                               "episodes": Obj(lambda: _episodes(), {}, None, {"slipping": []})}, finite=False),
    Case("slip", "grip_force_controller", {"detector": Obj(lambda: _slip_detector(), object(), None), "margin": POS, "N_max": POS}),
    # ------------------------------------------------------------------ servo
    Case("servo", "intrinsics", {"f": Num(1, 1000, "positive"), "cx": Num(0, 500), "cy": Num(0, 500)}, shape=(3, 3)),
    Case("servo", "project", {"P_C": Arr(("n", 3), 0.5, 2.0), "K": Obj(lambda: _K(), np.eye(2), np.zeros((3, 3)), "K")},
         {"n": (1, 4)}, shape=("n", 2)),
    Case("servo", "to_normalised", {"uv": Arr(("n", 2), 0, 500), "K": Obj(lambda: _K(), np.eye(2), "K")}, {"n": (1, 4)}, shape=("n", 2)),
    Case("servo", "interaction_matrix", {"x": Num(), "y": Num(), "Z": Num(0.1, 5, "positive")}, shape=(2, 6)),
    Case("servo", "interaction_matrix_pixels", {"u": Num(0, 500), "v": Num(0, 500), "Z": Num(0.1, 5, "positive"),
                                                "K": Obj(lambda: _K(), np.eye(2), None)}, shape=(2, 6)),
    Case("servo", "twist_exp", {"twist": Arr((6,)), "dt": Num(-1, 1)}, shape=(4, 4)),
    Case("servo", "pose", {"rotvec": Arr((3,)), "translation": Arr((3,))}, shape=(4, 4)),
    Case("servo", "ibvs_step", {"s": Arr(("n", 2), -0.5, 0.5), "s_star": Arr(("n", 2), -0.5, 0.5), "Z": Arr(("n",), 0.5, 2.0),
                                "gain": MU, "depth": value("current")}, {"n": (1, 4)}, shape=(6,)),
    Case("servo", "simulate_ibvs", {"P_W": Obj(lambda: _square_points(), np.zeros((4, 2)), "P"), "X_WC0": Obj(lambda: _x_star(), np.eye(3), None),
                                    "X_WC_star": Obj(lambda: _x_star(), 2 * np.eye(4)), "T": Num(0.02, 0.05, "positive"),
                                    "dt": Num(0.01, 0.02, "positive"), "gain": MU, "depth": Choice(("current", "desired", "mean", "fixed"))}),
    Case("servo", "simulate_pbvs", {"X_WC0": Obj(lambda: _x_star(), np.eye(3), None), "X_WC_star": Obj(lambda: _x_star(), 2 * np.eye(4)),
                                    "T": Num(0.02, 0.05, "positive"), "dt": Num(0.01, 0.02, "positive"), "gain": MU}),
    Case("servo", "in_view", {"uv": Arr(("n", 2), -10, 700), "width": Num(1, 640, "positive"), "height": Num(1, 480, "positive")},
         {"n": (1, 4)}, shape=("n",)),
    Case("servo", "limit_twist", {"twist": Arr((6,)), "v_max": POS, "w_max": POS}, shape=(6,)),
    Case("servo", "estimate_pose", {"uv": Obj(lambda: _pixels(), np.zeros((4, 3)), None), "P_W": Obj(lambda: _square_points(), np.zeros((3, 3))),
                                    "K": Obj(lambda: _K(), np.eye(2)), "X_WC_guess": Obj(lambda: _x_star(), "guess", np.eye(3))},
         shape=(4, 4), weight=0.3),
    Case("servo", "p3p_solutions", {"bearings": Obj(lambda: _bearings(), np.zeros((3, 3)), np.eye(3)[:2], None),
                                    "P_W": Obj(lambda: _square_points()[:3], np.zeros((2, 3)), "P"), "grid": Int(2, 2000)}, weight=0.3),
    Case("servo", "hamming_distance", {"a": Obj(lambda: np.zeros((2, 4), np.uint8), "ab", None, np.zeros((2, 4)), np.zeros((2, 4), np.uint8)[:, :0]),
                                       "b": Obj(lambda: np.ones((3, 4), np.uint8), "ab", np.zeros((3, 5), np.uint8))}, shape=(2, 3)),
    Case("servo", "match_descriptors", {"query": Obj(lambda: np.zeros((2, 4), np.uint8), None, np.zeros((2, 5), np.uint8)),
                                        "train": Obj(lambda: np.arange(12, dtype=np.uint8).reshape(3, 4), np.zeros((1, 4), np.uint8), "t"),
                                        "norm": Choice(("hamming", "l2")), "ratio": POS}, shape=(2,)),
    # ------------------------------------------------------------------ planning
    Case("planning", "grasp_frame", {"c1": Arr((3,), -1, -0.5), "c2": Arr((3,), 0.5, 1), "com": Arr((3,))}, shape=(4, 4)),
    Case("planning", "rotation_angle", {"R1": Obj(lambda: np.eye(3), np.eye(2), None), "R2": Obj(lambda: np.eye(3), "R")}),
    Case("planning", "load_mesh", {"path": Obj(lambda: _box_file(), *_bad_files(".stl"))}),
    Case("planning", "lab_mesh", {"name": Choice(("pawn", "nozzle")), "path": Obj(lambda: None, *_bad_files(".ply")[:-1])}, weight=0.3),
    Case("planning", "sample_mesh_grasps", {"mesh": Obj(lambda: _box(), "box", 42, None), "count": Int(1, 30),
                                            "width": Arr((2,), 0.0, 0.1), "clearance": MU, "seed": Int(0, 5)}, weight=0.5,
         answers=(ValueError,)),  # a random width may have min >= max (documented refusal)
    Case("planning", "sample_jaw_grasps", {"mesh": Obj(lambda: _box(), "box", 42, None), "count": Int(1, 30),
                                           "width": value((0.0, 0.1)), "clearance": MU, "table_z": Num(optional=True), "seed": Int(0, 5)}, weight=0.5),
    Case("planning", "rank_grasps", {"contacts": Arr(("k", 2, 3)), "normals": Arr(("k", 2, 3)),
                                     "metric": Obj(lambda: (lambda c, n: float(c.sum())), "metric", None)}, {"k": (1, 4)}, shape=("k",)),
    Case("planning", "percentile_among", {"values": Arr(("g",), empty_ok=True, allow_inf=True), "candidates": Arr(("k",), any_shape=True, allow_inf=True), "lower_is_better": Bool(),
                                          "rtol": Num(0, 1e-3, "nonneg")}, {"g": (0, 3), "k": (1, 4)}, shape=("g",)),
    Case("planning", "parallel_face_closure", {"width": POS, "mu": POS, "sigma_position": POS, "sigma_mu": Num(0, 0.5, "nonneg")}),
    Case("planning", "estimate_normals", {"points": Arr(("n", 3)), "k": Int(3, 5)}, {"n": (6, 10)}, shape=("n", 3)),
    Case("planning", "antipodal_pairs", {"points": P3, "outward_normals": N3, "mu": MU, "width": value((0.0, 0.5)),
                                         "count": Int(1, 10), "seed": Int(0, 5)}, {"n": (2, 8)}),
    Case("planning", "accessible", {"contacts": Obj(lambda: np.array([[0.0, -0.02, 0.05], [0.0, 0.02, 0.05]]), np.zeros((2, 3)), np.zeros((3, 3)), None),
                                    "approach": Arr((3,), 0.2, 1.0), "cloud": P3, "finger_radius": POS, "finger_length": POS,
                                    "exclude": MU, "clearance": MU}, {"n": (1, 6)}),
    Case("planning", "transform_points", {"X": Obj(lambda: np.eye(4), 2 * np.eye(4), np.eye(3), None), "points": P3}, {"n": (1, 4)}, shape=("n", 3)),
    Case("planning", "accessible_at_pose", {"contacts": Obj(lambda: np.array([[0.0, -0.02, 0.05], [0.0, 0.02, 0.05]]), np.zeros((3, 3))),
                                            "approach": Arr((3,), 0.2, 1.0), "cloud": P3,
                                            "X_WO": Obj(lambda: np.eye(4), 2 * np.eye(4), "X", None)}, {"n": (1, 6)}),
    Case("planning", "lab_grasp_ranks", {"mesh": Obj(lambda: _box(), "box", 7), "lab": Obj(lambda: _lab(), "lab", None, {"mu": 0.5}),
                                         "count": Int(1, 3), "samples": Int(1, 3)}, weight=0.0),  # bad inputs only: a real run takes seconds
    # ------------------------------------------------------------------ closure, planar, socp, metrics (owned by others)
    Case("closure", "cone_edges", {"f": Arr((3,), 0.2, 1.0), "mu": MU, "num_edges": Int(3, 8)}, shape=lambda r, kw: r.ndim == 2 and r.shape[1] == 3),
    Case("closure", "pyramid_friction", {"angle": Num(-3, 3, vector_ok=True), "mu": MU, "num_edges": Int(3, 8), "measure": Choice(("radial", "support"))}),
    Case("closure", "grasp_wrench_matrix", {"forces": N3, "points": P3, "friction_coeffs": MU, "num_edges": Int(3, 6)}, {"n": (1, 4)}),
    Case("closure", "is_in_form_closure", {"normals": Obj(lambda: _unit_square()[1], np.zeros((4, 2)), np.ones((4, 3)), None),
                                           "points": Arr((4, 2))}),
    Case("closure", "is_in_force_closure", {"forces": Obj(lambda: _unit_square()[1], np.zeros((4, 2)), None), "points": Arr((4, 2)),
                                            "friction_coeffs": MU, "num_edges": Int(3, 6)}),
    Case("closure", "two_contact_force_closure", {"points": Arr((2, 3)), "normals": Arr((2, 3), 0.2, 1.0), "friction_coeffs": MUS}),
    Case("planar", "feasible_cor_regions", {"wrenches": Arr((3, "n"), 0.2, 1.0, empty_ok=True), "tol": Num(1e-12, 1e-6, "positive")}, {"n": (1, 5)}),
    Case("planar", "graphical_form_closure", {"normals": Obj(lambda: _unit_square()[1], np.zeros((4, 2)), None), "points": Arr((4, 2))}),
    Case("planar", "graphical_force_closure", {"forces": Obj(lambda: _unit_square()[1][:2], np.zeros((2, 2)), None),
                                               "points": Arr((2, 2)), "friction_coeffs": MUS}),
    Case("socp", "grasp_map", {"normals": N3, "points": P3}, {"n": (1, 4)}),
    Case("socp", "grasp_optimization", {"grasp_normals": Obj(lambda: np.array([[1.0, 0.0], [-1.0, 0.0]]), np.zeros((2, 2)), None),
                                        "points": Arr((2, 2)), "friction_coeffs": Num(0.2, 1.0, "nonneg", vector_ok=True), "wrench_ext": Arr((3,))},
         answers=(ValueError, getattr(importlib.import_module("gradelib.socp"), "InfeasibleGraspError", ValueError)), weight=0.5),
    Case("socp", "is_admissible", {"forces": Arr((2, 2)), "normals": Obj(lambda: np.array([[1.0, 0.0], [-1.0, 0.0]]), np.zeros((2, 2))),
                                   "points": Arr((2, 2)), "friction_coeffs": MUS, "wrench_ext": Arr((3,)), "tol": Num(1e-9, 1e-3, "positive")}),
    Case("socp", "unit_wrenches", {"dim": Obj(lambda: 3, 4, 2.5, True, "3", None)}),
    Case("metrics", "ferrari_canny", {"normals": Obj(lambda: _unit_square()[1], np.zeros((4, 2)), None), "points": Arr((4, 2)),
                                      "friction_coeffs": MU, "norm": Choice(("L1", "Linf")), "num_edges": Int(3, 8),
                                      "torque_scale": Num(0.5, 2, "positive", optional=True)}, weight=0.5),
    Case("metrics", "pad_gamma", {"mu": MU, "radius": Num(0, 0.01, "nonneg"), "pressure": Choice(("uniform", "hertz"))}),
    Case("metrics", "hertz_contact_radius", {"force": Num(1e-3, 2, "positive", vector_ok=True), "curvature_radius": Num(1e-3, 2, "positive", vector_ok=True),
                                             "youngs_modulus": Num(1e3, 1e9, "positive", vector_ok=True),
                                             "poisson_ratio": Num(0, 0.49, "nonneg")}),
    # ------------------------------------------------------------------ phys101, bandits, gqcnn (owned by others)
    Case("phys101", "parse_clip_path", {"path": Obj(lambda: "phys101/scenarios/ramp/p_block_03/20_01/02/Camera_1.mp4", 123, None, "", "ramp/nothing")}),
    Case("phys101", "read_accelerations_log", {"path": Obj(lambda: str(ROOT / "data" / "phys101_ramp_accelerations.log"), *_bad_files(".log"))},
         raises=(FileNotFoundError,), weight=0.3),
    Case("bandits", "beta_update", {"alpha": Num(1, 3, "positive"), "beta": Num(1, 3, "positive"),
                                    "outcomes": Obj(lambda: [1, 0, 1], None, "x", [2, 0], [0.5], [[1, 0]])}),
    Case("bandits", "beta_mean", {"alpha": Arr(("k",), 0.5, 3, nonneg=True), "beta": Arr(("k",), 0.5, 3, nonneg=True)}, {"k": (1, 3)}, shape=("k",)),
    Case("gqcnn", "robust_label", {"robust_fc": Arr(("n",), 0, 1, any_shape=True, empty_ok=True), "threshold": Num(0, 1, "prob")}, {"n": (1, 5)}, shape=("n",)),
    Case("gqcnn", "split_by_object", {"object_id": Obj(lambda: np.array([0, 0, 1, 1, 2, 2, 3, 3]), None, "ids", np.array([0.5, 1.5])),
                                      "fraction": Num(0.1, 0.5, "prob"), "seed": Int(0, 5)}),
    # ------------------------------------------------------------------ datasets
    Case("shipped_data", "data_file", {"name": Obj(lambda: "lab/pawn.ply", None, 3, "", "nothing_here.npz")}, raises=(FileNotFoundError,)),
    Case("shipped_data", "lab_grasps", {"name": Choice(("pawn", "nozzle")), "path": Obj(lambda: None, *_bad_files(".npz")[:-1])},
         raises=(FileNotFoundError,), finite=True),
    # ------------------------------------------------------------------ plotting, widgets
    Case("plotting", "new_figure", {"nrows": Int(1, 2), "ncols": Int(1, 2), "width": Num(1, 6, "positive", optional=True), "height": Num(1, 6, "positive", optional=True)},
         weight=0.3),
    Case("plotting", "save_figure", {"fig": Obj(lambda: _figure(), "fig", None), "name": Obj(lambda: "fuzz_figure", "../x", "A B", None, 3)}, weight=0.3),
    Case("widgets", "square_contact", {"s": Num(0, 4)}),
    Case("widgets", "closure_view", {"positions": Arr(("n",), 0, 4), "friction_coeffs": MU}, {"n": (1, 4)}, weight=0.2),
    Case("widgets", "grasp_force_view", {"direction_deg": Num(-180, 180), "magnitude": POS, "mu": Num(0.05, 2, "nonneg")}, weight=0.2),
    Case("plotting", "colour_distances", {"colours": Obj(lambda: ["#000000", "#ffffff"], ["red", "#000000"], ["#000000"], None, ["#12345", "#000000"], 5)}),
    Case("views3d", "friction_cone_view", {"mu": Num(0.05, 5, "positive"), "edges": Obj(lambda: (3, 4, 8), (2,), (), (4, 4), ("x",), None)},
         weight=0.2),
    Case("views3d", "wrench_columns_view", {"G": Arr((6, "k"), -1, 1)}, {"k": (1, 6)}, weight=0.2),
    Case("views3d", "wrench_space_view", {"normals": N3, "points": P3, "friction_coeffs": MU, "num_edges": Int(3, 8),
                                          "torque_scale": Num(0.5, 2, "positive", optional=True)}, {"n": (1, 4)}, weight=0.2),
    Case("views3d", "decimate", {"vertices": Obj(lambda: _box_mesh().vertices, np.zeros((2, 2)), [[np.nan, 0, 0]] * 8, None),
                                 "faces": Obj(lambda: _box_mesh().faces, np.zeros((0, 3), int), [[0, 1, 99]], [[0.0, 1.0, 2.0]], None),
                                 "max_triangles": Int(4, 50)}),
    Case("views3d", "mesh_grasps_view", {"mesh": Obj(lambda: _box_mesh(), "pawn", None, _empty_mesh()),
                                         "contacts": Obj(lambda: np.full((3, 2, 3), 0.01), np.zeros((3, 1, 3)), np.full((3, 2, 3), np.nan), None),
                                         "scores": Obj(lambda: np.full(3, 0.5), np.full(3, 2.0), np.full(2, 0.5), [np.nan] * 3, "x", None),
                                         "trials": Int(1, 9), "max_triangles": Int(4, 100)}, weight=0.2),
    Case("views3d", "servo_view", {"P_W": Arr(("n", 3)), "runs": Obj(lambda: {"a": {"X_WC": np.stack([np.eye(4)] * 3)}}, {}, {"a": {}}, None,
                                                                    {"a": {"X_WC": np.full((2, 4, 4), np.nan)}}, {"a": {"X_WC": np.eye(4)}}),
                                   "plane_depth": POS, "plane_half_width": POS, "frames": Int(2, 20)}, {"n": (1, 5)}, weight=0.2),
    Case("views3d", "lift_view", {"recording": Obj(lambda: _recording(), None, "x", _recording(nan=True)),
                                  "parts": Obj(lambda: [(_box_mesh().vertices, _box_mesh().faces)], [], None, [(np.zeros((3, 3)), np.zeros((0, 3)))]),
                                  "max_triangles": Int(4, 100)}, weight=0.2),
    Case("views3d", "point_cloud_view", {"cloud": Arr(("n", 3)), "normal_length": POS, "finger_length": Num(0.01, 0.1, "positive"),
                                         "max_points": Int(1, 50), "max_normals": Int(1, 50), "max_pairs": Int(1, 50), "seed": Int(0, 9),
                                         "pairs": Obj(lambda: np.array([[0, 0]]), np.array([[0, 99]]), np.array([[0.0, 1.0]]), np.array([-1, 0]), [[0, 0, 0]]),
                                         "obstacle": Obj(lambda: np.array([[0.0, 0, 0], [1, 1, 1]]), np.ones((2, 3)), np.zeros((3, 3)), [[0, 0, 0], [1, 1, np.nan]])},
         {"n": (1, 5)}, weight=0.2),
]


# ---------------------------------------------------------------------------- fixtures used by rows
def _imp():
    from gradelib.control import ImpedanceController

    return ImpedanceController(1.0, 40.0, 400.0, 1.0)


def _wall():
    from gradelib.control import Wall

    return Wall()


def _hybrid():
    from gradelib.control import HybridController

    return HybridController(1.0)


def _ref(t):
    return (np.zeros(2), np.zeros(2), 1.0)


def _pad():
    from gradelib.slip import TaxelArray

    return TaxelArray(3)


def _slip_detector():
    from gradelib.slip import SlipDetector

    return SlipDetector(0.5)


def _episodes():
    from gradelib.slip import slip_benchmark_episodes

    if "episodes" not in _CACHE:
        _CACHE["episodes"] = slip_benchmark_episodes(1, T=0.2)
    return _CACHE["episodes"]


def _K():
    from gradelib.servo import intrinsics

    return intrinsics(500.0, 320.0, 240.0)


def _square_points():
    return np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.12, 0.0]])


def _pixels():
    from gradelib.servo import project

    X = _x_star()
    P_C = (_square_points() - X[:3, 3]) @ X[:3, :3]
    return project(P_C, _K())


def _bearings():
    X = _x_star()
    P_C = (_square_points()[:3] - X[:3, 3]) @ X[:3, :3]
    return P_C / np.linalg.norm(P_C, axis=1, keepdims=True)


def _lab():
    from gradelib.shipped_data import lab_grasps

    return lab_grasps("pawn")


def _box_file():
    path = _tmp() / "box.stl"
    if not path.exists():
        _box().export(path)
    return str(path)


def _figure():
    from gradelib.plotting import new_figure

    fig, _ = new_figure()
    return fig


# ============================================================================ round 2: the remaining public names
# (closure, planar, socp, metrics, bandits helpers; phys101, physics, sim, dataset, gqcnn). Fixtures are
# built lazily and cached for the session (_CACHE); expensive calls are bad-input rows only (weight 0).
def _cached(key, build):
    if key not in _CACHE:
        _CACHE[key] = build()
    return _CACHE[key]


def _two_finger():
    """Two opposed planar contacts (normals, points) on a unit-width part."""
    return np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([[-0.5, 0.0], [0.5, 0.0]])


def _square_wrenches():
    """(3, 4) planar wrenches of rank 3: a pinwheel of four frictionless contacts on the unit square."""
    from gradelib.closure import wrench

    normals = _unit_square()[1]
    points = np.array([[0.3, 1.0], [-1.0, 0.3], [-0.3, -1.0], [1.0, -0.3]])
    return wrench(normals, points).T


def _socp_data():
    from gradelib.socp import socp_canonical_form

    n, p = _two_finger()
    return _cached("socp_data", lambda: socp_canonical_form(n, p, 0.5, np.array([0.0, -1.0, 0.0])))


def _socp_field(name):
    return getattr(_socp_data(), name)


def _pair3():
    """A two-finger 3-D grasp: contacts (2, 3) on x, inward normals (2, 3)."""
    return np.array([[-0.02, 0.0, 0.0], [0.02, 0.0, 0.0]]), np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])


def _lab_dicts():
    from gradelib.shipped_data import lab_grasps
    from gradelib.planning import lab_mesh

    return _cached("lab_dicts", lambda: ({"pawn": lab_grasps("pawn")}, {"pawn": lab_mesh("pawn")}))


def _lab_rows():
    """Small separation rows in the shape of lab_trial_rows (metric values and trials per grasp)."""
    rng = np.random.default_rng(0)
    rows = []
    for g in range(6):
        trials = [int(g % 2), 1, int(g > 2), 0, 1]
        rows.append({"object": "pawn", "grasp": g, "trials": trials, "successes": sum(trials),
                     "force_closure": float(g % 2), "ferrari_canny_L1": float(rng.random()), "gravity_resistance_N": float(1 + g),
                     "robust_force_closure": float(rng.random()), "min_singular_value": float(rng.random()), "lever_arm_m": 0.01 * g})
    return rows


def _pool():
    rng = np.random.default_rng(1)
    return rng.random((4, 12)) < np.array([[0.2], [0.5], [0.8], [0.4]])


def _jaw_pairs():
    """(K, 2, 3) contacts and outward normals of K = 3 jaw grasps on the box."""
    c = np.array([[[-0.02, 0.0, 0.01 * k], [0.02, 0.0, 0.01 * k]] for k in range(1, 4)])
    n = np.array([[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]] * 3)
    return c, n


_BAD_DICTS = (None, "grasps", {"pawn": None}, [1, 2])


CASES += [
    # ------------------------------------------------------------------ closure
    Case("closure", "wrench", {"f": P3, "p": P3}, {"n": (1, 4)}, shape=("n", 6)),
    Case("closure", "grasp_wrench_matrix_batch", {"forces": Arr(("b", "m", 3), 0.2, 1.0), "points": Arr(("b", "m", 3)),
                                                  "friction_coeffs": MU, "num_edges": Int(3, 6)}, {"b": (1, 3), "m": (1, 3)},
         shape=lambda r, kw: r.shape[:2] == (kw["forces"].shape[0], 6)),
    Case("closure", "form_closure_program", {"F": Arr((3, "j"))}, {"j": (1, 6)}),
    Case("closure", "form_closure_program_batch", {"F": Arr(("b", 3, "j"), empty_ok=True),  # no columns: not in closure "max_pivots": Int(0, 60), "chunk": Int(1, 10),
                                                   "method": Choice(("auto", "compiled", "simplex"))}, {"b": (1, 3), "j": (1, 6)}, shape=("b",)),
    Case("closure", "balance_wrench", {"F": Arr((3, "j")), "w": Arr((3,))}, {"j": (1, 6)},
         shape=lambda r, kw: r is None or np.shape(r) == (kw["F"].shape[1],)),  # None: no balancing weights (documented)
    Case("closure", "minimum_friction", {"closure_at": Obj(lambda: (lambda mu: mu > 0.3), None, "closure", 3),
                                         "mu_max": Num(0.5, 5, "positive"), "rtol": Num(1e-6, 0.1, "positive")}),
    Case("closure", "is_in_force_closure_batch", {"forces": Arr(("b", "m", 3), 0.2, 1.0), "points": Arr(("b", "m", 3)),
                                                  "friction_coeffs": MU, "num_edges": Int(3, 6), "max_pivots": Int(0, 60),
                                                  "chunk": Int(1, 10), "method": Choice(("auto", "compiled", "simplex"))},
         {"b": (1, 3), "m": (1, 4)}, shape=("b",)),
    # ------------------------------------------------------------------ planar
    Case("planar", "CoRRegions", {k: Obj(lambda: np.array([[0.5, -0.5]]), None, "p", np.zeros((2, 3)), np.full((1, 2), np.nan), np.zeros((1, 2)) + 1j,
                                         np.zeros((2, 2, 2)), [[0.1, 0.2], [0.3]]) for k in ("plus", "minus", "translations")} | {"full_rank": Bool()}),
    Case("planar", "region_polygon", {"wrenches": Obj(lambda: _square_wrenches(), None, "W", np.zeros((2, 4)), np.full((3, 4), np.nan)),
                                      "sign": Obj(lambda: 1, 0, 2, 1.0, True, None, "+"), "box": Obj(lambda: (-2.0, 2.0, -2.0, 2.0), None, (1, 0, 0, 1), (0, 1, 2), "box", (0, np.nan, 0, 1))},
         shape=lambda r, kw: r.ndim == 2 and r.shape[1] == 2),
    Case("planar", "region_centroid", {"wrenches": Obj(lambda: _square_wrenches(), None, "W", np.zeros((2, 4))),
                                       "sign": Obj(lambda: -1, 0, 2.0, True, None), "box": Obj(lambda: (-2.0, 2.0, -2.0, 2.0), "box", (1, 0, 0, 1), (0, np.inf, 0, 1))},
         shape=lambda r, kw: r is None or np.shape(r) == (2,)),
    Case("planar", "rotation_power", {"wrenches": Arr((3, "j"), empty_ok=True), "centre": Arr((2,)), "sign": Obj(lambda: 1, 0, 1.5, True, None, "1")},
         {"j": (1, 5)}, shape=("j",)),
    Case("planar", "vertex_inward_normals", {"vertices": Obj(lambda: np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), None, np.zeros((4, 2)),
                                                             np.zeros((2, 2)), np.array([[0, 0], [1, 0], [1, 0], [0, 1.0]]), np.full((4, 2), np.nan), "V"),
                                             "k": Obj(lambda: 1, 4, -5, 1.5, True, None, "1")}, shape=(2, 2)),
    Case("planar", "is_inward_normal_at_vertex", {"vertices": Obj(lambda: np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), None, np.zeros((3, 3))),
                                                  "k": Obj(lambda: 0, 4, 0.5, None), "direction": Arr((2,), 0.2, 1.0), "tol": Num(1e-12, 1e-6, "positive")}),
    Case("planar", "plot_cor_regions", {"ax": Obj(lambda: _figure().axes[0], None, "ax", 3), "forces": Obj(lambda: _unit_square()[1], np.zeros((4, 2)), None),
                                        "points": Arr((4, 2)), "friction_coeffs": MU, "arrow": POS,
                                        "labels": Obj(lambda: None, "abcd", ["1", "2"], 5)}, weight=0.2),
    # ------------------------------------------------------------------ socp
    Case("socp", "SOCPData", {k: Obj(lambda k=k: _socp_field(k), *bad) for k, bad in {
        "h": (None, "h", np.array([np.nan] * 5), np.zeros(0), np.zeros((5, 1)) + 1j),
        "A": (None, "A", 3, []), "b": (None, "b", 3), "c": (None, "c", [np.zeros(2)] * 9), "d": (None, 7),
        "F": (None, "F", np.zeros((3, 4)), np.full((3, 5), np.inf)), "g": (None, "g", np.zeros(4), np.array([np.nan, 0, 0]))}.items()}),
    Case("socp", "socp_canonical_form", {"grasp_normals": Obj(lambda: _two_finger()[0], np.zeros((2, 2)), None, np.zeros((0, 2))),
                                         "points": Arr((2, 2)), "friction_coeffs": Num(0.2, 1.0, "nonneg", vector_ok=True), "wrench_ext": Arr((3,))}),
    Case("socp", "solve_socp_canonical", {"data": Obj(lambda: _socp_data(), None, "data", {"h": 1}, 3)}, shape=(5,),
         answers=(getattr(importlib.import_module("gradelib.socp"), "InfeasibleGraspError", ValueError),)),
    Case("socp", "solve_socp", {"x": Obj(lambda: _cvx_var(5), None, np.zeros(5), "x"), "As": Obj(lambda: _socp_field("A"), None, "A", 3),
                                "bs": Obj(lambda: _socp_field("b"), None, 3), "cs": Obj(lambda: _socp_field("c"), None, "c"),
                                "ds": Obj(lambda: _socp_field("d"), None, 2), "F": Obj(lambda: _socp_field("F"), None, np.zeros((3, 4)), "F"),
                                "g": Obj(lambda: _socp_field("g"), None, np.zeros(2), np.array([np.nan, 0, 0])),
                                "h": Obj(lambda: _socp_field("h"), None, np.zeros(3), np.full(5, np.inf)), "verbose": Bool()},
         weight=0.3, answers=(getattr(importlib.import_module("gradelib.socp"), "InfeasibleGraspError", ValueError),)),
    Case("socp", "grasp_optimization_cvxpy", {"grasp_normals": Obj(lambda: _two_finger()[0], np.zeros((2, 2)), None),
                                              "points": Arr((2, 2)), "friction_coeffs": Num(0.2, 1.0, "nonneg", vector_ok=True), "wrench_ext": Arr((3,))},
         answers=(ValueError, getattr(importlib.import_module("gradelib.socp"), "InfeasibleGraspError", ValueError)), weight=0.3),
    Case("socp", "precompute_force_closure", {"grasp_normals": Obj(lambda: _two_finger()[0], np.zeros((2, 2)), None),
                                              "points": Obj(lambda: _two_finger()[1], np.zeros((3, 2)), None, np.full((2, 2), np.nan)),
                                              "friction_coeffs": Num(0.2, 1.0, "nonneg", vector_ok=True)}, weight=0.0),  # 6 SOCPs per call
    # ------------------------------------------------------------------ metrics
    Case("metrics", "edge_wrenches", {"normals": N3, "points": P3, "friction_coeffs": MU, "num_edges": Int(3, 8),
                                      "torque_scale": Num(0.5, 2, "positive", optional=True), "gamma": Num(0, 0.01, "nonneg", optional=True)},
         {"n": (1, 4)}, shape=lambda r, kw: r.ndim == 3 and r.shape[0] == kw["normals"].shape[0] and r.shape[2] == 6),
    Case("metrics", "grasp_matrix_measures", {"normals": N3, "points": Arr(("n", 3), 0.2, 1.0),  # off the origin: torque_scale=None needs a length
                                              "torque_scale": Num(0.5, 2, "positive", optional=True)}, {"n": (1, 4)},
         shape=lambda r, kw: {"min_singular_value", "ellipsoid_volume", "isotropy", "singular_values"} <= set(r) and np.shape(r["singular_values"]) == (6,)),
    Case("metrics", "soft_finger_basis", {"normal": Arr((3,), 0.2, 1.0), "point": Arr((3,))}, shape=(6, 4)),
    Case("metrics", "soft_grasp_map", {"normals": N3, "points": P3}, {"n": (1, 4)}, shape=lambda r, kw: r.shape == (6, 4 * len(kw["points"]))),
    Case("metrics", "gravity_resistance", {"normals": Obj(lambda: _pair3()[1], np.zeros((2, 3)), None), "points": Obj(lambda: _pair3()[0], np.full((2, 3), np.nan), "p"),
                                           "friction_coeffs": MUS, "mass": POS, "com": Arr((3,), -0.01, 0.01), "gamma": Num(0, 0.01, "nonneg"),
                                           "soft": Bool(), "torsion": Choice(("decoupled", "elliptic"))}, finite=False, weight=0.3),  # inf: cannot hold
    Case("metrics", "two_contact_soft", {"points": Arr((2, 3)), "normals": Arr((2, 3), 0.2, 1.0), "friction_coeffs": MUS, "gamma": Num(0, 0.01, "nonneg")}),
    Case("metrics", "robust_force_closure", {"points": Obj(lambda: _pair3()[0], np.zeros((2, 2)), None), "normals": Obj(lambda: _pair3()[1], np.zeros((2, 3)), None),
                                             "friction_coeffs": MUS, "sigma_position": Num(0, 0.005, "nonneg"), "sigma_normal": Num(0, 0.2, "nonneg"),
                                             "sigma_mu": Num(0, 0.3, "nonneg"), "samples": Int(1, 20), "gamma": Num(0, 0.01, "nonneg", optional=True),
                                             "mesh": Obj(lambda: None, "box", 3), "seed": Int(0, 5), "num_edges": Int(3, 6),
                                             "method": Choice(("batch", "loop"))}, weight=0.5),
    Case("metrics", "two_finger_metrics", {"contacts": Obj(lambda: _pair3()[0], np.zeros((2, 3)), np.zeros((3, 3)), None),
                                           "outward_normals": Obj(lambda: -_pair3()[1], np.zeros((2, 3)), None), "mu": Num(0.1, 1, "nonneg"),
                                           "gamma": Num(0, 0.01, "nonneg"), "mass": POS, "com": Arr((3,), -0.01, 0.01),
                                           "mesh": Obj(lambda: None, "box", 3), "sigma_position": Num(0, 0.005, "nonneg"),
                                           "sigma_mu": Num(0, 0.3, "nonneg"), "samples": Int(1, 20), "seed": Int(0, 5)}, finite=False, weight=0.3),
    Case("metrics", "soft_hold_force", {"mass": POS, "mu": MU, "gamma": Num(0, 0.01, "nonneg"), "offset": Num(-0.05, 0.05),  # signed: either side of the jaw axis
                                        "torsion": Choice(("decoupled", "elliptic"))}, finite=False),  # inf when no force suffices (documented)
    Case("lab_report", "lab_report_qp", {"normals": Obj(lambda: _pair3()[1], np.zeros((2, 3)), np.zeros((2, 2)), None), "points": Obj(lambda: _pair3()[0], None, np.full((2, 3), np.inf)),
                                      "friction_coeffs": Num(0.1, 1, "nonneg", vector_ok=True), "mass": POS, "com": Arr((3,), -0.01, 0.01),
                                      "gamma": Num(0, 0.01, "nonneg", optional=True), "q_sign": Obj(lambda: 1.0, 0.5, np.nan, "1", None, True),
                                      "per_contact": Bool()}, finite=False, weight=0.3),
    Case("lab_report", "lab_trial_rows", {"grasps": Obj(lambda: _lab_dicts()[0], *_BAD_DICTS), "meshes": Obj(lambda: _lab_dicts()[1], *_BAD_DICTS),
                                       "mu": MU, "gamma": Num(0, 0.01, "nonneg"), "mass": POS, "sigma_position": Num(0, 0.005, "nonneg"),
                                       "sigma_mu": Num(0, 0.3, "nonneg"), "samples": Int(1, 3)}, weight=0.0),  # bad input only: a real run takes seconds
    Case("lab_report", "separation_table", {"rows": Obj(lambda: _lab_rows(), None, [], "rows", [{"trials": [1]}]),
                                         "names": Obj(lambda: ("force_closure", "lever_arm_m"), None, "force_closure", ("no_such_metric",), 3),
                                         "resamples": Int(1, 30), "permutations": Int(1, 30), "seed": Int(0, 5)}, finite=False),
    Case("lab_report", "gamma_sensitivity", {"grasps": Obj(lambda: _lab_dicts()[0], *_BAD_DICTS), "meshes": Obj(lambda: _lab_dicts()[1], *_BAD_DICTS),
                                          "gammas": Obj(lambda: [0.001], None, [], [0.0], [-1.0], "g", [np.nan]), "mu": MU, "mass": POS,
                                          "resamples": Int(1, 3), "permutations": Int(1, 3), "seed": Int(0, 5)}, weight=0.0),
    # ------------------------------------------------------------------ bandits
    Case("bandits", "beta_variance", {"alpha": Arr(("k",), 0.5, 3, nonneg=True), "beta": Arr(("k",), 0.5, 3, nonneg=True)}, {"k": (1, 3)}, shape=("k",)),
    Case("bandits", "thompson_choice", {"alpha": Arr(("k",), 0.5, 3, nonneg=True), "beta": Arr(("k",), 0.5, 3, nonneg=True),
                                        "rng": Obj(lambda: 0, -1, 2.5, None, "rng", True)}, {"k": (1, 3)},
         shape=lambda r, kw: 0 <= r < len(kw["alpha"])),
    Case("bandits", "grasp_kernel", {"contacts": Arr(("k", 2, 3), -0.05, 0.05), "outward_normals": Arr(("k", 2, 3), 0.2, 1.0),
                                     "position_scale": Num(1e-3, 0.01, "positive"), "normal_scale": Num(0.05, 1, "positive")}, {"k": (1, 4)}, shape=("k", "k")),
    Case("bandits", "outcome_pool", {"contacts": Obj(lambda: _jaw_pairs()[0], None, np.zeros((3, 3)), np.full((3, 2, 3), np.nan)),
                                     "outward_normals": Obj(lambda: _jaw_pairs()[1], None, np.zeros((2, 2, 3))), "mesh": Obj(lambda: _box(), "box", 3, None),
                                     "draws": Int(1, 3), "mu": Num(0.1, 1, "nonneg", vector_ok=True), "gamma": Num(1e-4, 0.01, "positive", optional=True),
                                     "sigma_position": Num(0, 0.005, "nonneg"), "sigma_mu": Num(0, 0.3, "nonneg"), "seed": Int(0, 5)},
         shape=lambda r, kw: r.shape == (3, kw["draws"]), weight=0.3),
    Case("bandits", "pull_table", {"pool": Obj(lambda: _pool(), None, np.zeros((0, 3), bool), "pool", np.full((2, 2), np.nan), np.zeros(4, bool)),
                                   "budget": Int(1, 20), "seed": Int(0, 5)}, shape=lambda r, kw: r.shape == (4, kw["budget"])),
    Case("bandits", "allocate", {"pool": Obj(lambda: _pool(), None, np.zeros((0, 3), bool), "pool"),
                                 "method": Choice(("uniform", "pruning", "thompson")), "budget": Int(1, 30), "seed": Int(0, 5),
                                 "kernel": value(None),  # used by "correlated" only: fuzzed in the next row
                                 "prior": Obj(lambda: (1.0, 1.0), None, (0.0, 1.0), (1.0, -1.0), (np.nan, 1.0), "prior", (1.0,)),
                                 "pulls_per_round": Int(1, 10), "prune_fraction": Num(0, 0.5, "prob")}),
    Case("bandits", "allocate", {"pool": Fixed(lambda: _pool()), "method": value("correlated"), "budget": Int(1, 30),
                                 "kernel": Obj(lambda: np.eye(4), None, np.eye(3), "k", np.full((4, 4), 2.0), np.full((4, 4), np.nan))}),
    Case("bandits", "Run", {"method": Obj(lambda: "uniform", None, 3, "nope"), "arms": Obj(lambda: np.array([0, 1]), None, np.array([0.5, 1.5]), "a"),
                            "outcomes": Obj(lambda: np.array([True, False]), None, np.zeros(3, bool), "o"),
                            "recommended": Obj(lambda: np.array([0, 0]), None, np.array([0.5, 0.0]), np.zeros(5, int)),
                            "counts": Obj(lambda: np.array([1, 1]), None, np.array([-1, 3]), "c"),
                            "alpha": Obj(lambda: np.array([1.0, 2.0]), None, np.array([np.nan, 1.0]), np.array([-1.0, 1.0])),
                            "beta": Obj(lambda: np.array([2.0, 1.0]), None, np.array([np.inf, 1.0])),
                            "survivors": Obj(lambda: np.array([True, True]), None, np.array([2, 0]), np.ones(3, bool))}),
    Case("bandits", "samples_to_within", {"true_p": Arr(("k",), 0, 1), "recommended": Obj(lambda: np.array([0, 1, 1, 0]), None, np.array([0.5, 1.0]), np.array([5, 0]), np.array([-1, 0]), "r"),
                                          "tolerance": Num(0, 0.5, "prob")}, {"k": (2, 3)}),
    Case("bandits", "compare_methods", {"pool": Obj(lambda: _pool(), None, np.zeros((4, 12), bool), "pool"), "budget": Int(1, 12), "seeds": Int(1, 2),
                                        "kernel": value(None), "tolerance": Num(0, 0.5, "prob"),
                                        "methods": Obj(lambda: ("uniform", "thompson"), None, ("nope",), "uniform", ()),
                                        "checkpoints": Obj(lambda: None, [0], [100], "c", [1.5])}, weight=0.3),
]


def _cvx_var(n):
    import cvxpy as cp

    return cp.Variable(n)


# ---------------------------------------------------------------------------- phys101, physics fixtures
_CLIP = "phys101/scenarios/ramp/p_block_03/20_01/02/Camera_1.mp4"


def _ramp():
    """30 synthetic clips (15 materials x 2 angles), 16 x 16 pixels: cheap to build and to feed a model."""
    from gradelib.phys101 import generate_synthetic

    return _cached("ramp", lambda: generate_synthetic(objects_per_material=1, trials=1, size=16))


def _ramp_field(name):
    return getattr(_ramp(), name)


def _small_log():
    """A 40-line excerpt of the real accelerations log (both angles of surface 1, several objects)."""
    def write():
        lines = [l for l in (ROOT / "data" / "phys101_ramp_accelerations.log").read_text().splitlines() if "_01/" in l]
        path = _tmp() / "small_accelerations.log"
        path.write_text("\n".join(lines[:20] + lines[-20:]) + "\n")
        return str(path)

    return _cached("small_log", write)


def _course_layout():
    """The homework's folder layout (accelerations.log and frames/*.jpg) for four clips."""
    def write():
        from PIL import Image

        from gradelib.phys101 import frame_path

        root = _tmp() / "layout"
        (root / "frames").mkdir(parents=True, exist_ok=True)
        lines = Path(_small_log()).read_text().splitlines()[18:22]
        (root / "accelerations.log").write_text("\n".join(lines) + "\n")
        for line in lines:
            Image.fromarray(np.full((20, 30, 3), 120, np.uint8)).save(root / frame_path(line.split()[0]))
        return str(root)

    return _cached("layout", write)


def _phys_model():
    from gradelib.physics import build_model

    return _cached("phys_model", lambda: build_model(num_classes=4, image_shape=(16, 16, 3)))


def _keras_model_or_none():
    return _cached("tiny_keras", lambda: _phys_model())


_BAD_DATA = (None, "data", {"accel": [1.0]}, np.zeros((3, 16, 16, 3)))


CASES += [
    # ------------------------------------------------------------------ phys101
    Case("phys101", "RampData", {k: Obj(lambda k=k: _ramp_field(k), *bad) for k, bad in {
        "images": (None, "img", np.zeros((30, 16, 16)), np.zeros((29, 16, 16, 3), np.uint8), np.full((30, 16, 16, 3), "x")),
        "theta": (None, "t", np.zeros((30, 1)), np.full(30, np.nan), np.zeros(29), np.zeros(30) + 1j),
        "accel": (None, np.full(30, np.inf), np.zeros(31), np.ones(30, bool)),
        "material": (None, np.zeros(30), np.zeros(29, int), "m"), "object": (None, np.full(30, 0.5)), "trial": (None, np.zeros((30, 1), int)),
        "units": (None, 3), "info": (None, "info", [1])}.items()}, shape=lambda r, kw: len(r) == 30),
    Case("phys101", "linear_predictions", {"train": Obj(lambda: _ramp(), *_BAD_DATA), "target": Obj(lambda: _ramp(), *_BAD_DATA),
                                           "by": Choice(("angle", "material", "object"))}),
    Case("phys101", "frame_path", {"clip": Obj(lambda: _CLIP, 123, None, b"x", ["a"])}),
    Case("phys101", "load_course_layout", {"root": Obj(lambda: _course_layout(), 123, None, "", str(_tmp() / "no_such_folder")),
                                           "surface": Obj(lambda: 1, 0, 3, 1.0, True, None), "size": Int(1, 16),
                                           "log_name": Obj(lambda: "accelerations.log", None, "", 3, "missing.log")},
         raises=(FileNotFoundError,), weight=0.3, shape=lambda r, kw: len(r) >= 1 and r.images.shape[1:] == (kw["size"], kw["size"], 3)),
    Case("phys101", "generate_synthetic", {"seed": Int(0, 5), "objects_per_material": Int(1, 1), "trials": Int(1, 1),
                                           "angles": Obj(lambda: (10, 20), None, (), (0, 20), (10, 90), (np.nan,), "10"),
                                           "size": Int(1, 8), "g": Num(1, 20, "positive"), "noise": Num(0, 0.5, "nonneg")},
         weight=0.3, shape=lambda r, kw: len(r) == 30),
    Case("phys101", "real_label_dataset", {"log_path": Obj(lambda: _small_log(), *_bad_files(".log")), "surface": Obj(lambda: 1, 0, 3, 1.5, None),
                                           "size": Int(1, 8), "seed": Int(0, 5)}, raises=(FileNotFoundError,), weight=0.3),
    Case("phys101", "homework_split", {"data": Obj(lambda: _ramp(), *_BAD_DATA), "batch_size": Int(1, 4), "val_batches": Int(0, 3), "seed": Int(0, 5)},
         shape=lambda r, kw: len(r) == 2 and len(r[0]) + len(r[1]) == 30),
    Case("phys101", "render_scene", {"theta": Num(0, 1.5), "material": Int(0, 14), "object_id": Int(0, 9),
                                     "rng": Obj(lambda: np.random.default_rng(0), None, 3, "rng", np.random.RandomState(0)), "size": Int(1, 12)},
         shape=lambda r, kw: r.shape == (kw["size"], kw["size"], 3)),
    Case("phys101", "constant_predictions", {"train": Obj(lambda: _ramp(), *_BAD_DATA), "target": Obj(lambda: _ramp(), *_BAD_DATA),
                                             "by": Choice(("angle", "material", "object"))}, shape=(30,)),
    Case("phys101", "constant_floors", {"train": Obj(lambda: _ramp(), *_BAD_DATA), "target": Obj(lambda: _ramp(), *_BAD_DATA), "batch_size": Int(1, 30)}),
    Case("phys101", "noise_floor", {"data": Obj(lambda: _ramp(), *_BAD_DATA), "sigma": Num(0, 1, "nonneg"), "batch_size": Int(1, 30)}),
    # ------------------------------------------------------------------ physics (one tiny untrained net per session; train runs one epoch)
    Case("physics", "AccelerationLaw", {"g_init": Num(1, 20, "positive"), "static": Bool()}, weight=0.3),
    Case("physics", "loss", {"y": Arr(("n",)), "y_hat": Arr(("n",))}, {"n": (1, 6)}, weight=0.3),
    Case("physics", "hinge_loss", {"y": Arr(("n",)), "a_raw": Arr(("n",))}, {"n": (1, 6)}, weight=0.3),
    Case("physics", "build_model", {"num_classes": Int(1, 4), "image_shape": Obj(lambda: (16, 16, 3), None, (16, 16), (16, 16, 1), (4, 4, 3), (16.5, 16, 3), "img"),
                                    "trunk": Obj(lambda: None, "trunk", 3), "nonneg_mu": Bool(), "g_init": Num(1, 20, "positive"), "static": Bool(),
                                    "mu_range": Obj(lambda: (-0.1, 0.6), None, (0.6, -0.1), (0.1, 0.1), (np.nan, 1), (0,), "mu"), "seed": Int(0, 5)}, weight=0.2),
    Case("physics", "build_baseline_model", {"num_classes": Int(1, 4), "image_shape": Obj(lambda: (16, 16, 3), None, (16, 16), (0, 16, 3)),
                                             "trunk": Obj(lambda: None, "trunk", 3), "seed": Int(0, 5)}, weight=0.2),
    Case("physics", "train", {"model": Obj(lambda: _phys_model(), None, "model", 3), "train_data": Obj(lambda: _ramp(), *_BAD_DATA),
                              "val_data": Obj(lambda: None, "val", 3), "epochs": Int(1, 1), "batch_size": Int(1, 30),
                              "learning_rate": Num(1e-4, 1e-2, "positive"), "seed": Int(0, 3), "verbose": Obj(lambda: 0, 3, -1, "0", 0.5),
                              "clipnorm": Num(0.5, 2, "positive", optional=True), "loss_fn": Obj(lambda: None, "loss", 3),
                              "callbacks": Obj(lambda: None, "cb", 3)},
         weight=0.0),  # bad input only: one epoch compiles and fits for seconds (more than TIME_LIMIT under load); tests/test_physics.py trains
    Case("physics", "predict", {"model": Obj(lambda: _phys_model(), None, "model", 3), "data": Obj(lambda: _ramp(), *_BAD_DATA), "clamp": Bool()},
         shape=(30,), weight=0.3),
    Case("physics", "batch_l2", {"y": Arr(("n",)), "y_hat": Arr(("n",)), "batch_size": Int(1, 4)}, {"n": (4, 8)}),
    Case("physics", "mu_gradients", {"model": Obj(lambda: _phys_model(), None, "model", 3), "data": Obj(lambda: _ramp(), *_BAD_DATA),
                                     "loss_fn": Obj(lambda: None, "loss", 3)}, shape=(30,), weight=0.3),
    Case("physics", "quiet_tensorflow", {"onednn": Bool()}),
    Case("physics", "build_object_model", {"num_objects": Int(1, 20), "num_classes": Int(1, 4), "embedding_dim": Int(1, 4),
                                           "g_init": Num(1, 20, "positive"), "mu_range": Obj(lambda: (-0.1, 0.6), None, (1, 0), "mu"), "seed": Int(0, 5)},
         weight=0.2),
    Case("physics", "real_label_runs", {"data": Obj(lambda: _ramp(), *_BAD_DATA), "split_seeds": Obj(lambda: (0,), None, (), (-1,), (0.5,), "0", 0),
                                        "model_seeds": Obj(lambda: (0,), None, [], (True,)), "epochs": Int(1, 1),
                                        "learning_rate": Num(1e-3, 0.05, "positive"), "g_init": Num(1, 20, "positive", optional=True)},
         weight=0.0),  # bad input only: a valid call trains a network
    Case("physics", "nonneg_copy", {"model": Obj(lambda: _phys_model(), None, "model", 3), "num_classes": value(4),
                                    "image_shape": Obj(lambda: (16, 16, 3), (64, 64, 3), (16, 16), "img")},
         weight=0.2),  # a valid call builds the constrained copy of the cached tiny net
    Case("physics", "g_scale_guess", {"data": Obj(lambda: _ramp(), *_BAD_DATA)}),
]


# ---------------------------------------------------------------------------- sim fixtures (the bar of the hand calculations)
def _bar():
    from gradelib.sim import bar

    return _cached("bar", bar)


def _bar_pose():
    from gradelib.sim import approach_frame

    return _cached("bar_pose", lambda: approach_frame([0, -0.015, 0], [0, 0.015, 0]))


def _bar_poses():
    return np.stack([_bar_pose(), _bar_pose()])


def _box_mesh():
    import trimesh

    return _cached("box_mesh", lambda: trimesh.creation.box((0.04, 0.04, 0.06)))


def _open_mesh():
    """A box with two faces removed: not watertight."""
    import trimesh

    box = _box_mesh()
    return trimesh.Trimesh(box.vertices, box.faces[2:], process=False)


def _bar_field(name):
    return getattr(_bar(), name)


def _study_rows():
    """grasp_study rows of the course box: 4 candidates, 2 trials each, 10 Monte Carlo samples."""
    from gradelib.sim import grasp_study

    return _cached("study", lambda: grasp_study(["box"], count=4, repeats=2, samples=10))


_BAD_OBJ = (None, "no_such_object", 3)
_BAD_POSE = (None, np.eye(3), 2 * np.eye(4), np.full((4, 4), np.nan), "pose")
_BAD_POSES = (None, np.eye(4), np.zeros((2, 3, 3)), np.full((1, 4, 4), np.nan), "poses")
_BAD_ROWS = (None, [], "rows", [{"object": "bar"}], {"object": "bar"})


def _sim_defaults():
    from gradelib.sim import Gripper, Settings

    return Gripper(), Settings()


_GRIPPER = Obj(lambda: _sim_defaults()[0], None, "sphere", 3, {"tip": "sphere"})
_SETTINGS = Obj(lambda: _sim_defaults()[1], None, "tuned", 3)
_NOISE = Obj(lambda: None, "noise", 0.1, {"position": 0.002})


CASES += [
    Case("sim", "Settings", {"cone": Choice(("elliptic", "pyramidal")), "impratio": Num(0.5, 100, "positive"),
                             "condim": Obj(lambda: 4, 5, 4.0, True, None, "4", -3), "multiccd": Bool(),
                             "integrator": Choice(("Euler", "implicit", "implicitfast", "RK4")), "timestep": Num(1e-4, 0.01, "positive"),
                             "noslip_iterations": Int(0, 20)}),
    Case("sim", "Gripper", {"tip": Choice(("sphere", "pad")), "tip_radius": Num(1e-3, 0.05, "positive"), "pad_size": Num(5e-3, 0.2, "positive"),
                            "max_opening": Num(0.02, 0.5, "positive"), "finger_length": Num(0.01, 0.5, "positive"),
                            "finger_mass": Num(0.01, 10, "positive"), "patch_radius": Num(1e-3, 0.1, "positive"),
                            "close_speed": Num(0.01, 10, "positive")}),
    Case("sim", "Gripper", {}, method="gamma", call_args={"friction": MU}),
    Case("sim", "SimObject", {k: Obj(lambda k=k: _bar_field(k), *bad) for k, bad in {
        "name": (None, 3), "mesh": (None, "bar"), "parts": (None, [], "parts", [(np.zeros((3, 2)), np.zeros((1, 3), int))]),
        "mass": (None, 0.0, -1.0, np.nan, "1", True), "com": (None, np.zeros(2), np.full(3, np.nan)),
        "inertia": (None, np.zeros((2, 2)), np.full((3, 3), np.inf), -np.eye(3)), "rest_z": (None, np.nan, "0")}.items()}),
    Case("sim", "TrialNoise", {"position": Num(0, 0.01, "nonneg"), "rotation": Num(0, 0.5, "nonneg"), "friction": Num(0, 1, "nonneg")}),
    Case("sim", "Trial", {"success": value(True), "reason": Obj(lambda: "lifted", None, "flew", 3, "collision"), "slip": Num(0, 0.01, "nonneg"),
                          "rotation": Num(0, 0.1, "nonneg"), "rise": Num(0, 0.1), "contacts": Int(0, 4), "friction": Num(0, 1, "nonneg")}),
    Case("sim", "convex_parts", {"mesh": Obj(lambda: _box_mesh(), None, "box", 3), "threshold": Num(0.01, 1.0, "positive"), "seed": Int(0, 3),
                                 "cache_dir": Obj(lambda: str(_tmp() / "parts-cache"), 3, b"dir"),
                                 "timeout": Obj(lambda: None, 0.0, -1.0, np.nan, -np.inf, "10", True)},
         shape=lambda r, kw: len(r) >= 1 and all(np.shape(v)[1:] == (3,) for v, f in r)),
    Case("sim", "parts_cover", {"mesh": Obj(lambda: _box_mesh(), None, "box", 3, _open_mesh()),
                                "parts": Obj(lambda: [(np.asarray(_box_mesh().vertices), np.asarray(_box_mesh().faces))], None, [], "parts",
                                             [(np.zeros((3, 2)), np.zeros((1, 3), int))], [(np.zeros((4, 3)), np.array([[0, 1, 9]]))]),
                                "samples": Int(0, 200), "seed": Int(0, 3)}, finite=False),  # covered is nan with samples=0 (documented)
    # (an open mesh WITH a mass is valid and goes to CoACD, 40-70 s and 238 s under load: row sim.sim_object+open, with a 1 s bound)
    Case("sim", "sim_object", {"obj": Obj(lambda: "box", *_BAD_OBJ), "mass": Num(0.05, 2, "positive", optional=True),
                               "decompose": Bool(), "name": Obj(lambda: None, 3, b"n")}),
    Case("sim", "bar", {"mass": Num(0.05, 2, "positive"), "size": Obj(lambda: (0.2, 0.03, 0.03), None, (0.2, 0.0, 0.03), (0.2, 0.03), (2.0, 0.03, 0.03),
                                                                     (np.nan, 0.03, 0.03), "size", (0.2, -0.03, 0.03))}),
    Case("sim", "approach_frame", {"c1": Arr((3,), -0.02, -0.01), "c2": Arr((3,), 0.01, 0.02),
                                   "approach": Obj(lambda: (0.0, 0.0, -1.0), None, (0, 0, 0), (1, 1, 1.0), (0, 0), "down", (0, 0, np.nan))},
         shape=(4, 4), answers=(ValueError,)),  # a random jaw axis may be parallel to the approach (documented refusal)
    Case("sim", "build_scene", {"obj": Obj(lambda: _bar(), *_BAD_OBJ), "gripper": _GRIPPER, "settings": _SETTINGS, "table_friction": MU}, weight=0.3),
    Case("sim", "pose_collides", {"obj": Obj(lambda: _bar(), *_BAD_OBJ), "grasp_pose": Obj(lambda: _bar_pose(), *_BAD_POSE),
                                  "gripper": _GRIPPER, "settings": _SETTINGS, "table_friction": MU}, weight=0.3),
    Case("sim", "TrialSettings", {"friction": Num(0.2, 1, "nonneg"), "grip_force": Num(1, 20, "positive"), "gripper": _GRIPPER,
                                  "settings": _SETTINGS, "table_friction": MU, "lift": Num(0.01, 0.1, "positive"),
                                  "slip_limit": Num(0, 0.05, "nonneg"), "rotation_limit": Num(0, 1, "nonneg"),
                                  "approach": Num(0, 0.01, "nonneg"), "approach_speed": Num(0.05, 0.5, "positive")}),
    Case("sim", "record_trial", {"obj": Obj(lambda: _bar(), *_BAD_OBJ), "grasp_pose": Obj(lambda: _bar_pose(), *_BAD_POSE),
                                 "every": Int(1, 2000), "friction": Num(0.2, 1, "nonneg")}, weight=0.0),
    Case("sim", "run_trial", {"obj": Obj(lambda: _bar(), *_BAD_OBJ), "grasp_pose": Obj(lambda: _bar_pose(), *_BAD_POSE),
                              "friction": Num(0.2, 1, "nonneg"), "grip_force": Num(1, 20, "positive"), "noise": _NOISE, "seed": Int(0, 3),
                              "gripper": _GRIPPER, "settings": _SETTINGS, "table_friction": MU, "lift": Num(0.01, 0.1, "positive"),
                              "slip_limit": Num(0, 0.05, "nonneg"), "rotation_limit": Num(0, 1, "nonneg"), "approach": Num(0, 0.01, "nonneg"),
                              "approach_speed": Num(0.05, 0.5, "positive"), "method": Choice(("rollout", "step", "fast"))}, weight=0.2),
    Case("sim", "contact_offsets", {"obj": Obj(lambda: _bar(), *_BAD_OBJ), "grasp_poses": Obj(lambda: _bar_poses(), *_BAD_POSES),
                                    "workers": Obj(lambda: None, 0, -1, 1.5, "2", True)}, finite=False, weight=0.0),  # nan where no tip touched
    Case("sim", "friction_threshold", {"obj": Obj(lambda: _bar(), *_BAD_OBJ), "grasp_pose": Obj(lambda: _bar_pose(), *_BAD_POSE),
                                       "hi": Num(0.5, 3, "positive"), "tol": Obj(lambda: 0.05, 0.0, -1.0, np.nan, 1e-300, "0.1", None, True)},
         weight=0.0),  # bad input only: a bisection runs a dozen trials
    Case("sim", "run_trials", {"obj": Obj(lambda: _bar(), *_BAD_OBJ), "grasp_poses": Obj(lambda: _bar_poses(), *_BAD_POSES), "repeats": Int(1, 2),
                               "noise": _NOISE, "seed": Int(0, 3), "workers": Obj(lambda: None, 0, -1, 1.5, "2", True),
                               "method": Choice(("rollout", "step", "fast"))}, weight=0.0),
    Case("sim", "candidate_grasps", {"obj": Obj(lambda: _bar(), *_BAD_OBJ), "count": Int(1, 5), "seed": Int(0, 3),
                                     "width": Obj(lambda: (0.005, 0.075), None, (0.08, 0.01), (-0.01, 0.05), (0.01,), (0.0, np.inf), "w"),
                                     "approach": Obj(lambda: (0.0, 0.0, -1.0), None, (0, 0, 0), (0, 0), "down"), "gripper": _GRIPPER, "settings": _SETTINGS},
         weight=0.3),
    Case("sim", "grasp_study", {"objects": Obj(lambda: ["box"], None, [], "box", [3]), "count": Int(1, 2), "repeats": Int(1, 2),
                                "noise": Obj(lambda: _cached("noise", lambda: importlib.import_module("gradelib.sim").TrialNoise(0.002, 0.05, 0.2)), None, "noise", 0.1),
                                "friction": Num(0.2, 1, "nonneg"), "grip_force": Num(1, 20, "positive"), "mass": Num(0.05, 1, "positive"),
                                "seed": Int(0, 3), "gripper": _GRIPPER, "settings": _SETTINGS, "decompose": Bool(), "metrics": Bool(), "samples": Int(1, 10),
                                "method": Choice(("fast", "rollout", "step"))},
         weight=0.0),  # bad input only: candidates, trials and metrics
    Case("sim", "rerun", {"rows": Obj(lambda: _study_rows(), *_BAD_ROWS), "repeats": Int(1, 2), "noise": Obj(lambda: importlib.import_module("gradelib.sim").TrialNoise(), "noise", 0.1),
                          "friction": Num(0.2, 1, "nonneg"), "grip_force": Num(1, 20, "positive"), "mass": Num(0.05, 1, "positive"), "decompose": Bool(),
                          "gripper": _GRIPPER, "settings": _SETTINGS, "approach": Num(0, 0.01, "nonneg"), "approach_speed": Num(0.05, 0.5, "positive"),
                          "reasons": Bool(), "workers": Obj(lambda: None, 0, 1.5, "2"), "method": Choice(("fast", "rollout", "step"))}, weight=0.0),  # noise=None: no noise (as run_trial)
    Case("sim", "lab_trials", {"folder": Obj(lambda: None, 3, str(_tmp() / "no_such_lab")), "repeats": Int(1, 1),
                               "noise": Obj(lambda: importlib.import_module("gradelib.sim").TrialNoise(), "noise", 0.1),  # None: no noise
                               "friction": Num(0.2, 1, "nonneg"), "grip_force": Num(1, 20, "positive"), "mass": Num(0.05, 1, "positive"),
                               "seed": Int(0, 3), "objects": Obj(lambda: ("pawn",), None, (), "pawn", (3,), ("no_such_object",)),
                               "gripper": _GRIPPER, "approach": Num(0, 0.01, "nonneg"), "approach_speed": Num(0.05, 0.5, "positive"),
                               "method": Choice(("fast", "rollout", "step"))},
         raises=(FileNotFoundError,), weight=0.0),
    Case("sim", "metric_aucs", {"rows": Obj(lambda: _study_rows(), *_BAD_ROWS), "names": Obj(lambda: ("force_closure", "lever_arm_m"), None, "force_closure", ("nope",), (3,)),
                                "resamples": Int(1, 30), "seed": Int(0, 3), "within_object": Bool()}, finite=False),  # nan with one outcome class
    Case("sim", "per_object_aucs", {"rows": Obj(lambda: _study_rows(), *_BAD_ROWS), "names": Obj(lambda: ("force_closure",), None, "force_closure", ("nope",)),
                                    "resamples": Int(1, 30), "seed": Int(0, 3)}, finite=False),
]


# ---------------------------------------------------------------------------- dataset, gqcnn fixtures
def _dataset():
    """A finished one-object dataset (a box, 2 grasps, 1 trial each), built once, synchronously (no cluster)."""
    def build():
        from gradelib.grasp_dataset import build_dataset

        out = _tmp() / "dataset"
        build_dataset(out, objects=1, grasps_per_object=2, repeats=1, robust_samples=5, scheduler="synchronous", progress=False)
        return str(out)

    return _cached("dataset", build)


def _dataset_columns():
    from gradelib.grasp_dataset import load_dataset

    return _cached("dataset_columns", lambda: load_dataset(_dataset()))


def _fresh_dir():
    import itertools

    counter = _CACHE.setdefault("dirs", itertools.count())
    return str(_tmp() / f"build-{next(counter)}")


class ClusterStarted(RuntimeError):
    """Raised by the patched LocalCluster: a build got past its argument checks and started a cluster."""


class _NoCluster:
    """Context: dask.distributed.LocalCluster raises instead of starting processes (bad input must be refused first)."""

    def __enter__(self):
        import dask.distributed

        self.saved = dask.distributed.LocalCluster

        def refuse(*args, **kwargs):
            raise ClusterStarted("a LocalCluster was started: the arguments were not refused before the cluster")

        dask.distributed.LocalCluster = refuse
        return self

    def __exit__(self, *exc):
        import dask.distributed

        dask.distributed.LocalCluster = self.saved
        return False


def _object_spec():
    from gradelib.grasp_dataset import make_objects

    return _cached("spec", lambda: make_objects(1)[0])


def _cam():
    from gradelib.gqcnn import Camera

    return _cached("cam", lambda: Camera.overhead(height=0.5, size=32))


def _box_pose():
    from gradelib.gqcnn import resting_pose

    return resting_pose(_box_mesh())


def _depth():
    from gradelib.gqcnn import render_depth

    return _cached("depth", lambda: render_depth(_box_mesh(), _cam(), _box_pose()))


def _centers_axes():
    return np.array([[0.0, 0.0, 0.03], [0.005, 0.0, 0.02]]), np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def _gqcnn():
    from gradelib.gqcnn import build_gqcnn

    return _cached("gqcnn", lambda: build_gqcnn(size=8, filters=(2, 2), hidden=4))


def _gq_features():
    rng = np.random.default_rng(0)
    return {"crop": rng.normal(0, 0.01, (8, 8, 8)), "depth": rng.uniform(0.45, 0.5, 8)}


_BAD_DIRS = (None, 3, b"d", str(_tmp() / "no_such_dataset"))
_BAD_MESH = (None, "box", 3)
_BAD_CAM = ("camera", 3, np.eye(4))
_Y8 = np.array([0, 1, 0, 1, 1, 0, 1, 0])

CASES += [
    # ------------------------------------------------------------------ dataset (no cluster ever starts in this file)
    Case("grasp_dataset", "ObjectSpec", {"object_id": Int(0, 5), "kind": Choice(("box", "cylinder", "bar")),
                                   "params": Obj(lambda: {}, None, "p", [1, 2]), "seed": Int(0, 5)}),
    Case("grasp_dataset", "make_objects", {"count": Int(1, 3), "seed": Int(0, 5),
                                     "kinds": Obj(lambda: ("box", "bar"), None, "box", (), ("box", "box"), ("teapot",), (3,))},
         shape=lambda r, kw: len(r) == kw["count"]),
    Case("grasp_dataset", "object_seed", {"seed": Int(0, 5), "object_id": Int(0, 9), "stream": Int(0, 1)}),
    Case("grasp_dataset", "sim_object", {"spec": Obj(lambda: _object_spec(), None, "box", 3, {"kind": "box"})}, weight=0.3),
    Case("grasp_dataset", "build_dataset", {"out_dir": Obj(lambda: _fresh_dir(), None, 3, True, str(Path(_bad_files(".npz")[0]))),
                                      "objects": Obj(lambda: 1, 0, -1, 1.5, True, None, "1", [], ["box"], np.float64(1.0)),
                                      "grasps_per_object": Int(1, 2), "repeats": Int(1, 2), "seed": Int(0, 3),
                                      "scheduler": Obj(lambda: None, 3, "localhost:8786", b"tcp://x", ["tcp://x"]),
                                      "workers": Int(1, 2), "progress": Obj(lambda: False, None, 1, "no", 0.0),
                                      "friction": Num(0.1, 1, "positive"), "grip_force": Num(1, 20, "positive"),
                                      "noise_position": Num(0, 0.01, "nonneg"), "noise_rotation": Num(0, 0.1, "nonneg"),
                                      "noise_friction": Num(0, 0.5, "nonneg"), "robust_samples": Int(1, 5), "approach": Num(0, 0.01, "nonneg"),
                                      "shard_size": Int(1, 2)},
         weight=0.0, guard=_NoCluster),  # bad input only; LocalCluster raises ClusterStarted (a defect) if a bad value gets that far
    Case("grasp_dataset", "load_dataset", {"path": Obj(lambda: _dataset(), *_BAD_DIRS, _bad_files(".npz")[0]), "allow_partial": Bool()},
         shape=lambda r, kw: len(r) == 2 and len(r[0]["object_id"]) == 2),
    Case("grasp_dataset", "load_parts", {"path": Obj(lambda: _dataset(), *_BAD_DIRS), "object_id": Obj(lambda: 0, -1, 1, 0.5, True, None, "0")},
         shape=lambda r, kw: len(r) >= 1),
    Case("grasp_dataset", "dataset_costs", {"path": Obj(lambda: _dataset(), *_BAD_DIRS)}),
    # ------------------------------------------------------------------ gqcnn (one untrained 8-pixel net per session)
    Case("gqcnn", "Camera", {"fx": Num(100, 1000, "positive"), "fy": Num(100, 1000, "positive"), "cx": Num(0, 31), "cy": Num(0, 31),
                             "width": Int(2, 32), "height": Int(2, 32),
                             "pose": Obj(lambda: _cam().pose, None, np.eye(3), np.eye(4), 2 * _cam().pose, np.full((4, 4), np.nan), "pose")}),
    Case("gqcnn", "resting_pose", {"mesh": Obj(lambda: _box_mesh(), *_BAD_MESH)}, shape=(4, 4)),
    Case("gqcnn", "render_depth", {"mesh": Obj(lambda: _box_mesh(), *_BAD_MESH), "camera": Obj(lambda: _cam(), None, *_BAD_CAM),
                                   "object_pose": Obj(lambda: _box_pose(), np.eye(3), 2 * np.eye(4), np.full((4, 4), np.inf), "X")},
         shape=(32, 32), weight=0.3),
    Case("gqcnn", "grasp_angle", {"camera": Obj(lambda: _cam(), None, *_BAD_CAM), "center": Arr((3,), -0.02, 0.02), "axis": Arr((3,), 0.2, 1.0),
                                  "object_pose": Obj(lambda: None, np.eye(3), "X", np.full((4, 4), np.nan))}),
    Case("gqcnn", "grasp_crop", {"depth": Obj(lambda: _depth(), None, np.zeros((5, 5)), np.full((32, 32), np.nan), "d"),
                                 "camera": Obj(lambda: _cam(), None, *_BAD_CAM), "center": Arr((3,), -0.02, 0.02), "axis": Arr((3,), 0.2, 1.0),
                                 "size": Int(1, 9), "scale": Num(1e-3, 0.01, "positive"), "object_pose": Obj(lambda: None, np.eye(3), "X")},
         shape=lambda r, kw: r.shape == (kw["size"], kw["size"])),
    Case("gqcnn", "grasp_crops", {"depth": Obj(lambda: _depth(), None, np.zeros((5, 5))), "camera": Obj(lambda: _cam(), None, *_BAD_CAM),
                                  "centers": Arr(("k", 3), -0.02, 0.02), "axes": Arr(("k", 3), 0.2, 1.0), "size": Int(1, 9),
                                  "scale": Num(1e-3, 0.01, "positive"), "object_pose": Obj(lambda: None, np.eye(3), "X")}, {"k": (1, 3)},
         shape=lambda r, kw: r[0].shape == (len(kw["centers"]), kw["size"], kw["size"]) and r[1].shape == (len(kw["centers"]),)),
    Case("gqcnn", "default_camera", {"mesh": Obj(lambda: _box_mesh(), *_BAD_MESH), "object_pose": Obj(lambda: None, np.eye(3), "X", np.full((4, 4), np.nan))}),
    Case("gqcnn", "object_features", {"mesh": Obj(lambda: _box_mesh(), *_BAD_MESH), "centers": Obj(lambda: _centers_axes()[0], None, np.zeros((2, 2)), np.full((2, 3), np.nan)),
                                      "axes": Obj(lambda: _centers_axes()[1], None, np.zeros((2, 3)), np.zeros((3, 3))),
                                      "camera": Obj(lambda: _cam(), *_BAD_CAM), "object_pose": Obj(lambda: _box_pose(), np.eye(3), "X"),
                                      "size": Int(1, 9), "scale": Num(1e-3, 0.01, "positive")}, weight=0.3),
    Case("gqcnn", "dataset_features", {"columns": Obj(lambda: _dataset_columns()[0], None, {}, "columns", {"object_id": np.zeros(2)}),
                                       "specs": Obj(lambda: _dataset_columns()[1], None, [], "specs", [3]),
                                       "camera": Obj(lambda: _cam(), *_BAD_CAM), "size": Int(1, 9), "scale": Num(1e-3, 0.01, "positive")}, weight=0.3),
    Case("gqcnn", "lift_label", {"lift": Arr(("n",), 0, 1, any_shape=True), "threshold": Num(0, 1, "prob")}, {"n": (1, 5)}, shape=("n",)),
    Case("gqcnn", "build_gqcnn", {"size": Int(4, 8), "crop_scale": Num(1e-3, 0.1, "positive"), "depth_mean": Num(0.1, 1), "depth_scale": Num(0.01, 0.1, "positive"),
                                  "filters": Obj(lambda: (2, 2), None, (), (0, 2), (2.5, 2), "16", 3), "hidden": Int(1, 4), "seed": Int(0, 3)}, weight=0.2),
    Case("gqcnn", "train_gqcnn", {"features": Obj(lambda: _gq_features(), None, {}, "f", {"crop": np.zeros((8, 8, 8))}, {"crop": np.zeros((8, 8, 8)), "depth": np.zeros(7)}),
                                  "labels": Obj(lambda: _Y8, None, np.zeros(7), np.full(8, 2), "y", np.full(8, np.nan)), "epochs": Int(1, 1),
                                  "batch_size": Int(1, 8), "learning_rate": Num(1e-4, 1e-2, "positive"), "seed": Int(0, 3),
                                  "augment": Obj(lambda: True, "yes"), "balance": Obj(lambda: True, "yes"),  # one bad value each (if accepted, it trains)
                                  "validation": Obj(lambda: None, "v", 3, (1, 2, 3))},
         weight=0.0),  # bad input only: a valid call compiles and fits (tests/test_gqcnn.py trains)
    Case("gqcnn", "score_grasps", {"model": Obj(lambda: _gqcnn(), None, "model", 3), "crops": Obj(lambda: _gq_features()["crop"], None, np.zeros((8, 9, 9)), np.full((8, 8, 8), np.nan), "c"),
                                   "depths": Obj(lambda: _gq_features()["depth"], None, np.zeros(7), np.full(8, np.inf), "d")}, shape=(8,), weight=0.3),
    Case("gqcnn", "accuracy", {"scores": Arr((8,), 0, 1), "labels": Obj(lambda: _Y8, None, np.zeros(7), np.full(8, 2), "y"),
                               "groups": Obj(lambda: None, np.zeros(7), "g", np.full(8, np.nan)), "threshold": Num(0, 1, "prob"),
                               "resamples": Int(1, 30), "seed": Int(0, 3)}),
    Case("gqcnn", "heldout_scores", {"scores": Obj(lambda: {"a": np.linspace(0, 1, 8)}, None, "s", {"a": np.zeros(7)}, {"a": np.full(8, np.nan)}, [np.zeros(8)]),
                                     "labels": Obj(lambda: _Y8, None, np.zeros(7), np.full(8, 2)), "object_id": Obj(lambda: np.repeat(np.arange(4), 2), None, np.zeros(7), "ids"),
                                     "resamples": Int(1, 30), "seed": Int(0, 3)}, finite=False),  # nan interval when no resample has both classes
]


# ============================================================================ extreme magnitudes (issue 28)
# Valid values only (the bad ones are tried by the rows above): finite answers, or a ValueError saying what overflows.
HUGE = Num(-1e300, 1e300, fuzz=False)
HUGE_POS = Num(1e-300, 1e300, fuzz=False)
HUGE_NONNEG = Num(0.0, 1e300, fuzz=False)
HUGE_2, HUGE_P2, HUGE_P3 = Arr((2,), -1e300, 1e300, fuzz=False), Arr(("n", 2), -1e300, 1e300, fuzz=False), Arr(("n", 3), -1e300, 1e300, fuzz=False)
OVERFLOW = "overflows float64"
_GAIN = st.one_of(st.sampled_from([0.0, 5e-324, 1e-300, 1.0, 1e300]), st.floats(0.0, 1e300))
_MASS = st.one_of(st.sampled_from([5e-324, 1e-300, 1.0, 1e300]), st.floats(1e-300, 1e300))


def _control(name, **kwargs):
    return getattr(importlib.import_module("gradelib.control"), name)(**kwargs)


def _pid_strategy():
    from gradelib.control import PIDForceController

    return st.builds(PIDForceController, kp=_GAIN, ki=_GAIN, kd=_GAIN, u_max=st.floats(0.1, 100.0),
                     T_t=st.none() | st.floats(1e-9, 10.0), anti_windup=st.booleans())


def _hybrid_strategy():
    from gradelib.control import HybridController

    return st.builds(HybridController, m=_MASS, kp=_GAIN, kv=_GAIN, kf=_GAIN, ki=_GAIN, bv=_GAIN,
                     S=st.sampled_from([(1.0, 0.0), (0.0, 1.0), (0.5, 0.5), (1.0, 1.0)]))


def _law_inputs(rows_mu, rows_theta, mu_shape=None):
    return [np.full(mu_shape or (rows_mu, 1), 0.2, "float32"), np.full((rows_theta, 1), 0.35, "float32")]


class _QuickDecompose:
    """Guard of the open-mesh row: CoACD is stopped after 1 s (sim.DECOMPOSE_TIMEOUT), with a cache of its own."""

    def __enter__(self):
        sim = importlib.import_module("gradelib.sim.scene")
        self.saved = sim.DECOMPOSE_TIMEOUT, os.environ.get("GRADELIB_CACHE")
        sim.DECOMPOSE_TIMEOUT = 1.0
        os.environ["GRADELIB_CACHE"] = str(_tmp() / "open-mesh-cache")
        return self

    def __exit__(self, *exc):
        importlib.import_module("gradelib.sim.scene").DECOMPOSE_TIMEOUT = self.saved[0]
        if self.saved[1] is None:
            os.environ.pop("GRADELIB_CACHE", None)
        else:
            os.environ["GRADELIB_CACHE"] = self.saved[1]
        return False


_STEP_ARGS = {"t": value(0.0), "x": HUGE, "v": HUGE, "f_meas": HUGE, "x_d": HUGE, "dt": value(1e-3)}
_STEP_AT_REST = {"t": 0.0, "x": 0.0, "v": 0.0, "dt": 1e-3}
_HUGE = {"answers": (ValueError,), "answer_text": OVERFLOW}

CASES += [
    Case("geometry", "cross2", {"a": HUGE_P2, "b": HUGE_P2}, {"n": (1, 4)}, shape=("n",), tag="huge", **_HUGE,
         examples=(lambda: {"a": np.array([[1e200, 1e200]]), "b": np.array([[1e200, 1e200]])},  # was NaN (inf - inf), is 0
                   lambda: {"a": np.array([[1e300, 1e300]]), "b": np.array([[1e300, -1e300]])})),  # was -inf
    Case("geometry", "wrench", {"f": HUGE_P2, "p": HUGE_P2}, {"n": (1, 4)}, shape=("n", 3), tag="huge2d", **_HUGE,
         examples=(lambda: {"f": np.array([[1e200, 1e200]]), "p": np.array([[1e200, 1e200]])},)),
    Case("geometry", "wrench", {"f": HUGE_P3, "p": HUGE_P3}, {"n": (1, 4)}, shape=("n", 6), tag="huge", **_HUGE,
         examples=(lambda: {"f": np.array([[1e300, 0.0, 0.0]]), "p": np.array([[0.0, 1e300, 0.0]])},)),  # was -inf
    Case("control", "second_order_metrics", {"M": HUGE_POS, "B": HUGE_POS, "K": HUGE_POS}, tag="huge", **_HUGE,
         examples=(lambda: {"M": 0.01, "B": 1e300, "K": 0.09},  # was a ZeroDivisionError
                   lambda: {"M": 1e-300, "B": 1.0, "K": 1e300})),  # was numpy's LinAlgError
    Case("control", "simulate_1d", {"controller": Built(_pid_strategy), "wall": Obj(lambda: _wall()), "target": Num(-2, 2, fuzz=False),
                                    "T": value(0.05), "dt": value(1e-3), "m": Num(0.1, 10, fuzz=False)}, tag="pid", **_HUGE,
         examples=(lambda: {"controller": _control("PIDForceController", kp=5e-324, ki=1.0, kd=5e-324, u_max=0.5), "wall": _wall(),
                            "target": 1.0, "T": 0.05, "dt": 1e-3, "m": 1.0},)),  # was [5e-324, nan, ...]
    Case("control", "AdmittanceController", {"M_d": HUGE_POS, "B_d": HUGE_NONNEG, "K_d": HUGE_NONNEG, "m": HUGE_POS, "kp": HUGE_POS,
                                             "kv": HUGE_POS}, method="__call__", call_args=_STEP_ARGS, tag="huge", **_HUGE,
         examples=(lambda: {"M_d": 1.0, "B_d": 1.0, "K_d": 1e12, "m": 1e300, "kp": 4e4, "kv": 400.0, "f_meas": 1.0, "x_d": 0.01,
                            **_STEP_AT_REST},  # was inf
                   lambda: {"M_d": 1.0, "B_d": 0.0, "K_d": 1e12, "m": 1e-300, "kp": 1e300, "kv": 1e303, "f_meas": 1.0, "x_d": 0.01,
                            **_STEP_AT_REST})),  # was inf, is 1e10
    Case("control", "ImpedanceController", {"M_d": HUGE_POS, "B_d": HUGE_NONNEG, "K_d": HUGE_NONNEG, "m": HUGE_POS},
         method="__call__", call_args=_STEP_ARGS, tag="huge", **_HUGE,
         examples=(lambda: {"M_d": 1e-300, "B_d": 0.0, "K_d": 1e10, "m": 1e-300, "f_meas": 0.0, "x_d": 10.0, **_STEP_AT_REST},)),
    Case("control", "HybridController", {"m": HUGE_POS, "kp": HUGE_NONNEG, "kv": HUGE_NONNEG, "kf": HUGE_NONNEG, "ki": HUGE_NONNEG,
                                         "bv": HUGE_NONNEG, "S": Arr((2,), 0.0, 1.0, fuzz=False)}, method="__call__",
         call_args={"t": value(0.0), "p": HUGE_2, "v": HUGE_2, "f_meas": HUGE_2, "ref": Obj(lambda: _ref(0.0)), "dt": value(1e-3)},
         shape=(2,), tag="huge", **_HUGE,
         examples=(lambda: {"m": 1e300, "kp": 400.0, "kv": 40.0, "kf": 0.5, "ki": 20.0, "bv": 40.0, "S": (1.0, 0.0), "t": 0.0,
                            "p": np.zeros(2), "v": np.array([0.0, 1e10]), "f_meas": np.array([0.0, 1.0]),
                            "ref": (np.array([0.01, 0.0]), np.zeros(2), 1.0), "dt": 1e-3},)),  # was [4e300, nan]
    Case("control", "simulate_planar", {"controller": Built(_hybrid_strategy), "reference": Obj(lambda: _ref), "T": value(0.01),
                                        "dt": value(1e-3), "m": HUGE_POS, "k_e": HUGE_NONNEG, "b_e": HUGE_NONNEG, "mu_table": HUGE_NONNEG,
                                        "p0": HUGE_2}, tag="huge", **_HUGE,
         examples=(lambda: {"controller": _control("HybridController", m=1e300, kp=1e300), "reference": _ref, "T": 0.01, "dt": 1e-3,
                            "m": 1e300, "k_e": 2e4, "b_e": 20.0, "mu_table": 0.2, "p0": np.zeros(2)},  # was nan
                   lambda: {"controller": _control("HybridController", m=1e300), "reference": _ref, "T": 0.01, "dt": 1e-3,
                            "m": 1e300, "k_e": 2e4, "b_e": 20.0, "mu_table": 0.2, "p0": np.zeros(2)})),
    Case("physics", "AccelerationLaw", {"g_init": value(9.81), "static": Bool(fuzz=False)}, method="__call__",
         call_args={"inputs": Obj(lambda: _law_inputs(3, 3), _law_inputs(3, 2), _law_inputs(3, 3, mu_shape=(3,)))},  # was InvalidArgumentError
         shape=lambda r, kw: tuple(r.shape) == (3, 1) and bool(np.isfinite(np.asarray(r)).all()), weight=0.3),
    Case("sim", "sim_object", {"obj": Obj(lambda: _open_mesh()), "mass": Num(0.05, 2, "positive", fuzz=False), "decompose": value(True)},
         guard=_QuickDecompose, weight=0.02, tag="open", answers=(ValueError,), answer_text=r"decompose=False"),  # CoACD ran 40-70 s
]


# ---------------------------------------------------------------------------- stats (the course's statistics)
_LAB6 = np.array([0, 1, 0, 1, 1, 0])
_LABELS6 = Obj(lambda: _LAB6, np.array([0, 1, 2, 0, 1, 0]), np.zeros(5, int), None)
_BUDGET = Num(0, 100, "nonneg", optional=True)  # None: no run censored
_ALTERNATIVES = Choice(("two-sided", "new_better", "baseline_better"))
CASES += [
    Case("stats", "wilson_interval", {"successes": Obj(lambda: 3, -1, 6, 2.5, True, None), "n": Obj(lambda: 5, 0, 2.5, True, None, 2),
                                      "level": Num(0.5, 0.99, "prob")}),
    Case("stats", "roc_auc", {"scores": Arr((6,)), "labels": _LABELS6, "strata": Obj(lambda: None, np.zeros(4), "s", np.full(6, np.nan))}),
    Case("stats", "stratified_auc", {"scores": Arr((6,)), "labels": _LABELS6,
                                     "strata": Obj(lambda: np.array([0, 0, 0, 1, 1, 1]), None, np.zeros(4), "s", np.full(6, np.nan))}),
    Case("stats", "bootstrap_auc", {"scores": Arr((6,)), "labels": _LABELS6,
                                    "groups": Obj(lambda: None, np.zeros(5), "g", np.full(6, np.nan)), "resamples": Int(1, 50), "seed": Int(0, 5),
                                    "strata": Obj(lambda: None, np.zeros((6, 2)), np.zeros(4), "s"), "method": Choice(("counts", "loop"))},
         finite=False),  # nan interval: documented
    Case("stats", "paired_auc_difference", {"scores": Arr((6,)), "other": Arr((6,)), "labels": _LABELS6,
                                            "groups": Obj(lambda: None, np.zeros(5), "g", np.full(6, np.nan)),
                                            "strata": Obj(lambda: None, np.zeros(4), "s"), "resamples": Int(1, 30), "seed": Int(0, 3)},
         finite=False),  # nan interval when no resample has both classes (documented)
    Case("stats", "permutation_auc", {"scores": Arr((6,)), "labels": _LABELS6, "groups": Obj(lambda: None, np.zeros(5), "g", np.full(6, np.nan)),
                                      "strata": Obj(lambda: None, np.zeros(4), "s", np.full(6, np.nan)), "permutations": Int(1, 50),
                                      "seed": Int(0, 3)}, finite=False),  # nan p without pairs (documented)
    Case("stats", "grasp_separation", {"scores": Arr(("k",)), "outcomes": Obj(lambda: np.array([[1, 0], [0, 0], [1, 1], [0, 1]]), None, np.zeros((3, 2)), np.zeros(4), "o", np.full((4, 2), np.nan)),
                                       "resamples": Int(1, 50), "permutations": Int(1, 50), "seed": Int(0, 5)}, {"k": (4, 4)}, finite=False),
    Case("stats", "rank_agreement", {"real": Arr(("k",), 0, 5), "simulated": Arr(("k",), 0, 5), "resamples": Int(1, 30), "permutations": Int(1, 30),
                                     "seed": Int(0, 3)}, {"k": (3, 6)}, finite=False),  # nan correlation when a side is constant (documented)
    Case("stats", "bootstrap_mean", {"values": Arr((6,), 0, 1, any_shape=True), "groups": Obj(lambda: None, np.zeros(5), "g", np.full(6, np.nan)),
                                     "resamples": Int(1, 30), "seed": Int(0, 3)}),
    Case("stats", "median_interval", {"samples": Arr(("n",), 0, 5), "resamples": Int(1, 50), "seed": Int(0, 3),
                                      "level": Num(0.5, 0.99, "prob")}, {"n": (1, 6)}),
    Case("stats", "paired_ratio", {"baseline": Arr(("n",), 1, 50, nonneg=True), "new": Arr(("n",), 1, 50, nonneg=True),
                                   "resamples": Int(1, 50), "seed": Int(0, 5), "level": Num(0.5, 0.99, "prob"),
                                   "statistic": Choice(("median", "total", "geomean")), "budget": _BUDGET}, {"n": (1, 5)}),
    Case("stats", "sign_test", {"baseline": Arr(("n",), 0, 50), "new": Arr(("n",), 0, 50), "lower_is_better": Obj(lambda: True, None, 1, "yes"),
                                "budget": _BUDGET, "alternative": _ALTERNATIVES}, {"n": (1, 5)}, finite=False),  # nan p: no decided unit
    Case("stats", "sign_test", {"baseline": Arr(("n",), 0, 1), "new": Arr(("n",), 0, 1), "lower_is_better": value(False),
                                "alternative": _ALTERNATIVES}, {"n": (1, 5)}, finite=False, tag="scores"),  # scores: no budget
    Case("stats", "wilcoxon_test", {"baseline": Arr(("n",), 0, 50), "new": Arr(("n",), 0, 50), "lower_is_better": Bool(),
                                    "budget": _BUDGET, "alternative": _ALTERNATIVES}, {"n": (1, 5)}, finite=False),  # nan: censored or no difference
    Case("stats", "paired_comparison", {"baseline": Arr(("n",), 1, 50, nonneg=True), "new": Arr(("n",), 1, 50, nonneg=True), "budget": _BUDGET,
                                        "statistic": Choice(("median", "total", "geomean")), "resamples": Int(1, 30), "seed": Int(0, 3),
                                        "level": Num(0.5, 0.99, "prob")}, {"n": (1, 5)}, finite=False),
    Case("stats", "censored_total", {"values": Arr(("n",), 0, 50), "budget": Num(0, 100, "nonneg")}, {"n": (1, 5)}),
]


# ============================================================================ known defects in modules owned by others
# (module, function, argument) -> reason. Each is xfail(strict=True): fix the module, then delete the entry.
KNOWN: dict = {
}

# Public names not fuzzed, with the reason.
SKIP = {
    "control": {},
    "plotting": {"use_course_style": "no arguments", "figure_dir": "no arguments"},
    "widgets": {"closure_widget": "builds ipywidgets (needs a kernel); its view closure_view is fuzzed",
                "grasp_force_widget": "builds ipywidgets; grasp_force_view is fuzzed",
                "physics_view": "needs a trained Keras model", "physics_browser": "needs a trained Keras model"},
    "shipped_data": {"data_dir": "no arguments"},
    "grasp_dataset": {"main": "the command line: argparse exits (SystemExit 2, a usage line) on bad argv by design; every option "
                        "goes to build_dataset, fuzzed here; tests/grasp_dataset/test_grasp_dataset.py runs the CLI"},
    "planning": {"course_objects": "no arguments"},
    "views3d": {"View3D": "the container the view functions return (figure JSON and its summary); built only by them",
                "plotly_js_path": "no arguments"},
    "validation": {},
    "sim": {"Recording": "the poses record_trial returns (read by views3d.lift_view, which validates them: fuzzed there)"},
}


# ============================================================================ running one call
class CallTimeout(Exception):
    pass


def _alarm(signum, frame):
    raise CallTimeout()


def _call(case, kwargs):
    """Call the case with ``kwargs``; returns (result, exception, seconds). Never longer than TIME_LIMIT
    for Python code (a C loop that ignores signals is caught when it returns, by its duration)."""
    fn = getattr(importlib.import_module(f"gradelib.{case.module}"), case.name)
    if case.module in ("physics", "gqcnn", "widgets") and "tf" not in _CACHE:
        _CACHE["tf"] = importlib.import_module("gradelib.physics")._keras()  # the first import is not the call's time
    COUNT["inputs"] += 1
    use_alarm = hasattr(signal, "setitimer")
    if use_alarm:
        old = signal.signal(signal.SIGALRM, _alarm)
        signal.setitimer(signal.ITIMER_REAL, TIME_LIMIT)
    start = time.perf_counter()
    guard = case.guard() if case.guard else contextlib.nullcontext()
    try:
        guard.__enter__()
        if case.method:
            ctor = {k: v for k, v in kwargs.items() if k in case.args}
            call = {k: v for k, v in kwargs.items() if k in (case.call_args or {})}
            result, error = getattr(fn(**ctor), case.method)(**call), None
        else:
            result, error = fn(**kwargs), None
    except CallTimeout as exc:
        result, error = None, exc
    except Exception as exc:  # noqa: BLE001 -- judged by the caller
        result, error = None, exc
    finally:
        guard.__exit__(None, None, None)
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)
        import matplotlib.pyplot as plt

        plt.close("all")
    return result, error, time.perf_counter() - start


def _names_argument(message: str, name: str) -> bool:
    return re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])", message) is not None


def _shown(kwargs):
    return {k: (f"array{np.shape(v)} {np.asarray(v).dtype}" if isinstance(v, np.ndarray) else repr(v)[:60]) for k, v in kwargs.items()}


def _judge_bad(case, kwargs, name):
    """None if the bad value for ``name`` was refused properly, else what went wrong."""
    result, error, seconds = _call(case, kwargs)
    COUNT["bad"] += 1
    if seconds > TIME_LIMIT or isinstance(error, CallTimeout):
        return f"took {seconds:.1f} s (limit {TIME_LIMIT} s)"
    if error is None:
        return f"accepted, returned {type(result).__name__}"
    if not isinstance(error, (ValueError, TypeError) + case.raises):
        return f"{type(error).__name__}: {str(error)[:120]}"
    name = case.names.get(name, name)
    bad = kwargs.get(name)
    if isinstance(bad, str) and os.path.basename(bad) and os.path.basename(bad) in str(error):
        return None  # a file problem names the file (the loaders' rule)
    if not _names_argument(str(error), name):
        return f"message does not name {name!r}: {type(error).__name__}: {str(error)[:120]}"
    return None


def _finite(x) -> bool:
    if isinstance(x, (bool, np.bool_, str, bytes)) or x is None:
        return True
    if isinstance(x, dict):
        return all(_finite(v) for v in x.values())
    if isinstance(x, (list, tuple)):
        return all(_finite(v) for v in x)
    if isinstance(x, (int, float, np.number)):
        return bool(np.isfinite(x))
    if isinstance(x, np.ndarray):
        return x.dtype.kind not in "fc" or bool(np.all(np.isfinite(x)))
    return True  # objects (controllers, meshes, figures)


def _shape_ok(case, result, kwargs, sizes) -> bool:
    if case.shape is None:
        return True
    if callable(case.shape):
        return bool(case.shape(result, kwargs))
    want = tuple(sizes[d] if isinstance(d, str) else d for d in case.shape)
    return np.shape(result) == want


def _all_specs(case):
    return {**case.args, **(case.call_args or {})}


def _draw_sizes(data, case):
    return {d: data.draw(st.integers(lo, hi), label=f"size {d}") for d, (lo, hi) in sorted(case.sizes.items())}


def _draw_valid(data, case, sizes):
    out = {}
    for k, spec in _all_specs(case).items():
        strategy = spec.valid_with(sizes) if isinstance(spec, Arr) else spec.valid()
        out[k] = data.draw(strategy, label=k)
    return out


def _default_sizes(case):
    return {d: max(lo, 1) if hi >= 1 else lo for d, (lo, hi) in case.sizes.items()}


def _valid_defaults(case, sizes):
    """One deterministic valid value per argument (the midpoints), for the exhaustive bad-value test."""
    out = {}
    for k, spec in _all_specs(case).items():
        if isinstance(spec, Arr):
            shape = spec.dims(sizes)
            ramp = np.arange(int(np.prod(shape))).reshape(shape) % 7 / 7.0 if shape else 0.5
            out[k] = spec.lo + (spec.hi - spec.lo) * (0.25 + 0.5 * ramp) if spec.hi > spec.lo else np.full(shape, spec.lo)
        elif isinstance(spec, Num):
            out[k] = float(min(max(0.5, spec.lo if spec.kind not in ("positive", "nonneg", "prob") else max(spec.lo, 1e-3)), spec.hi))
        elif isinstance(spec, Int):
            out[k] = spec.lo
        elif isinstance(spec, Choice):
            out[k] = spec.options[0]
        elif isinstance(spec, Bool):
            out[k] = True
        else:
            out[k] = spec.factory()
    return out


def _bad_values(spec, sizes):
    return spec.bad_with(sizes) if isinstance(spec, Arr) else spec.bad()


def _module_or_skip(module):
    try:
        return importlib.import_module(f"gradelib.{module}")
    except ModuleNotFoundError as exc:
        if exc.name == f"gradelib.{module}":
            pytest.skip(f"gradelib.{module} does not exist yet")
        raise


def _examples(case):
    return max(1, int(round(BASE.max_examples * case.weight))) if case.weight > 0 else 0


# ============================================================================ the tests
BAD_PARAMS = []
for _case in CASES:
    for _arg, _spec in _all_specs(_case).items():
        if _spec.fuzz:
            marks = []
            reason = KNOWN.get((_case.module, _case.name + (f".{_case.method}" if _case.method else ""), _arg))
            if reason:
                marks.append(pytest.mark.xfail(strict=True, reason=reason))
            BAD_PARAMS.append(pytest.param(_case, _arg, id=f"{_case.id}-{_arg}", marks=marks))


@pytest.mark.parametrize("case, arg", BAD_PARAMS)
def test_bad_argument(case, arg):
    """Every canonical bad value of the argument's kind is refused, naming it, within the time limit."""
    _module_or_skip(case.module)
    sizes = _default_sizes(case)
    base = _valid_defaults(case, sizes)
    failures = []
    for bad in _bad_values(_all_specs(case)[arg], sizes):
        kwargs = dict(base, **{arg: bad})
        problem = _judge_bad(case, kwargs, arg)
        if problem:
            failures.append(f"{case.id}({arg}={_shown({arg: bad})[arg]}): {problem}")
    assert not failures, "\n".join(failures)


RANDOM_BAD = [pytest.param(c, id=c.id, marks=[pytest.mark.xfail(strict=True, reason=r) for (m, f, a), r in KNOWN.items()
                                               if (m, f) == (c.module, c.name + (f".{c.method}" if c.method else "")) and a == "*random*"])
              for c in CASES if any(s.fuzz for s in _all_specs(c).values()) and c.weight > 0]


@pytest.mark.parametrize("case", RANDOM_BAD)
def test_random_bad_input(case):
    """Hypothesis: valid arguments with one of them corrupted at random (NaN/inf anywhere, out of range)."""
    _module_or_skip(case.module)
    fuzzed = [k for k, s in _all_specs(case).items() if s.fuzz and not isinstance(s, Fixed)]
    if not fuzzed:
        pytest.skip("only fixed-object arguments (covered by test_bad_argument)")

    @settings(BASE, max_examples=_examples(case))
    @given(st.data())
    def run(data):
        sizes = _draw_sizes(data, case)
        kwargs = _draw_valid(data, case, sizes)
        name = data.draw(st.sampled_from(fuzzed), label="corrupted argument")
        spec = _all_specs(case)[name]
        kwargs[name] = data.draw(spec.corrupt_with(sizes) if isinstance(spec, Arr) else spec.corrupt(), label="bad value")
        problem = _judge_bad(case, kwargs, name)
        assert problem is None, f"{case.id}({_shown(kwargs)}): {problem}"

    run()


VALID = [pytest.param(c, id=c.id, marks=[pytest.mark.xfail(strict=True, reason=r) for (m, f, a), r in KNOWN.items()
                                         if (m, f) == (c.module, c.name + (f".{c.method}" if c.method else "")) and a == "*valid*"])
         for c in CASES if c.weight > 0]


def _judge_valid(case, kwargs, sizes):
    """A valid call: finite, of the documented shape, within the time limit, or one of the row's documented answers."""
    result, error, seconds = _call(case, kwargs)
    COUNT["valid"] += 1
    shown = _shown(kwargs)
    assert seconds <= TIME_LIMIT and not isinstance(error, CallTimeout), f"{case.id}({shown}) took {seconds:.1f} s"
    if error is not None:
        assert isinstance(error, case.answers), f"{case.id}({shown}) raised {type(error).__name__}: {error}"
        assert case.answer_text is None or re.search(case.answer_text, str(error)), \
            f"{case.id}({shown}) raised {type(error).__name__} without {case.answer_text!r}: {error}"
        return
    if case.finite:
        assert _finite(result), f"{case.id}({shown}) returned non-finite values"
    assert _shape_ok(case, result, kwargs, sizes), f"{case.id}({shown}) returned shape {np.shape(result)}"


@pytest.mark.parametrize("case", VALID)
def test_random_valid_input(case):
    """Hypothesis: valid arguments give a finite result of the documented shape, within the time limit.
    The row's ``examples`` (reported defects) are tried first."""
    _module_or_skip(case.module)
    for example in case.examples:
        _judge_valid(case, example(), _default_sizes(case))

    @settings(BASE, max_examples=_examples(case))
    @given(st.data())
    def run(data):
        sizes = _draw_sizes(data, case)
        _judge_valid(case, _draw_valid(data, case, sizes), sizes)

    run()


# ============================================================================ malformed dataset files
def _corrupt(out: Path, kind: str) -> str:
    """Damage a copy of the session's dataset in ``out`` one way; returns the file name the error must name."""
    import hashlib
    import json

    manifest_path, shard, log = out / "manifest.json", out / "shard-00000.npz", out / "log.jsonl"
    manifest = json.loads(manifest_path.read_text())

    def rehash():  # the manifest (and the log) record the damaged shard's new sha256, so only its contents are wrong
        digest = hashlib.sha256(shard.read_bytes()).hexdigest()
        manifest["done"]["shard-00000.npz"]["sha256"] = digest
        manifest_path.write_text(json.dumps(manifest))
        log.write_text("")

    if kind == "truncated_shard":
        shard.write_bytes(shard.read_bytes()[:200])
        return shard.name
    if kind == "truncated_shard_rehashed":
        shard.write_bytes(shard.read_bytes()[:200])
        rehash()
        return shard.name
    if kind == "shard_missing_key":
        with np.load(shard) as z:
            arrays = {k: z[k] for k in z.files if k != "lift"}
        with open(shard, "wb") as f:
            np.savez(f, **arrays)
        rehash()
        return shard.name
    if kind == "shard_not_npz":
        shard.write_text("clip 1 2.5\n", encoding="utf-16")
        rehash()
        return shard.name
    if kind == "manifest_not_json":
        manifest_path.write_text("{not json")
        return manifest_path.name
    if kind == "manifest_utf16":
        manifest_path.write_text(json.dumps(manifest), encoding="utf-16")
        return manifest_path.name
    if kind.startswith("manifest_without_"):
        del manifest[kind[len("manifest_without_"):]]
        manifest_path.write_text(json.dumps(manifest))
        return manifest_path.name
    if kind == "manifest_wrong_types":
        manifest.update(shards="shard-00000.npz", done=[], parameters=None)
        manifest_path.write_text(json.dumps(manifest))
        return manifest_path.name
    if kind == "log_garbage":
        log.write_bytes(b"\x00\xff{not json\n")
        return log.name
    if kind == "log_utf16":
        log.write_text('{"shard": "shard-00000.npz"}\n', encoding="utf-16")
        return log.name
    raise AssertionError(kind)


CORRUPTIONS = ["truncated_shard", "truncated_shard_rehashed", "shard_missing_key", "shard_not_npz", "manifest_not_json",
               "manifest_utf16", "manifest_without_shards", "manifest_without_objects",
               "manifest_without_parameters", "manifest_without_fingerprint", "manifest_wrong_types", "log_garbage", "log_utf16"]
READERS = {"load_dataset": lambda p: importlib.import_module("gradelib.grasp_dataset").load_dataset(p),
           "load_parts": lambda p: importlib.import_module("gradelib.grasp_dataset").load_parts(p, 0),
           "dataset_costs": lambda p: importlib.import_module("gradelib.grasp_dataset").dataset_costs(p)}
# (reader, damage) pairs where the damaged part is not read, so accepting it is right (a manifest without "done" is
# not among the damages: the log restores it, by design)
NOT_READ = {("dataset_costs", k) for k in CORRUPTIONS if k.startswith(("truncated", "shard"))} | {
    ("load_parts", "shard_missing_key"), ("load_parts", "manifest_without_objects"), ("load_parts", "manifest_without_parameters"),
    ("dataset_costs", "manifest_without_parameters")}
FILE_PARAMS = [pytest.param(reader, kind, id=f"{reader}-{kind}",
                            marks=[pytest.mark.xfail(strict=True, reason=KNOWN[("grasp_dataset", reader, f"file:{kind}")])]
                            if ("grasp_dataset", reader, f"file:{kind}") in KNOWN else [])
               for reader in READERS for kind in CORRUPTIONS]


@pytest.mark.parametrize("reader, kind", FILE_PARAMS)
def test_dataset_malformed_files(reader, kind, tmp_path):
    """A damaged dataset file gives a ValueError (CorruptShardError is one) naming the file, never another exception."""
    import shutil

    _module_or_skip("grasp_dataset")
    out = tmp_path / "dataset"
    shutil.copytree(_dataset(), out)
    name = _corrupt(out, kind)
    COUNT["inputs"] += 1
    COUNT["bad"] += 1
    try:
        result = READERS[reader](str(out))
    except ValueError as exc:
        assert name in str(exc), f"{reader} on {kind}: the message does not name {name}: {exc}"
        return
    except Exception as exc:  # noqa: BLE001 -- the defect being reported
        pytest.fail(f"{reader} on {kind}: {type(exc).__name__}: {str(exc)[:160]}")
    if (reader, kind) in NOT_READ:
        return  # the damage is in a part this reader does not read
    pytest.fail(f"{reader} on {kind}: accepted, returned {type(result).__name__}")


MODULES = ["geometry", "validation", "closure", "planar", "socp", "metrics", "lab_report", "planning", "control", "slip", "servo",
           "phys101", "physics", "shipped_data", "sim", "plotting", "widgets", "views3d", "bandits", "grasp_dataset", "gqcnn",
           "stats"]


@pytest.mark.parametrize("module", MODULES)
def test_every_public_name_is_fuzzed_or_skipped(module):
    """Every name in a module's __all__ exists and is a row of CASES, listed in SKIP with a reason, an exception class
    (raised, not called) or a constant (not callable: nothing to fuzz). Strict: a new public function fails it."""
    mod = _module_or_skip(module)
    names = getattr(mod, "__all__", None)
    assert names, f"gradelib.{module} has no __all__"
    absent = [n for n in names if not hasattr(mod, n)]
    assert not absent, f"gradelib.{module}.__all__ lists names the module does not define: {absent}"
    rows = {c.name for c in CASES if c.module == module}
    skipped = SKIP.get(module, {})
    assert all(isinstance(r, str) and len(r) > 10 for r in skipped.values()), f"gradelib.{module}: every SKIP entry needs a reason"
    stale = sorted(set(skipped) - set(names)) + sorted(rows - set(names))
    assert not stale, f"gradelib.{module}: rows or SKIP entries for names not in __all__: {stale}"

    def exempt(obj):
        return not callable(obj) or (isinstance(obj, type) and issubclass(obj, BaseException))

    missing = [n for n in names if not exempt(getattr(mod, n)) and n not in rows and n not in skipped]
    assert not missing, f"gradelib.{module}: add a row to CASES or a reason to SKIP for {missing}"


@pytest.fixture(scope="module", autouse=True)
def _write_count():
    yield
    out = ROOT / "build" / "fuzz-count.txt"
    out.parent.mkdir(exist_ok=True)
    out.write_text(f"profile {PROFILE}: {COUNT['inputs']} inputs tried ({COUNT['bad']} bad, {COUNT['valid']} valid) "
                   f"over {len(CASES)} rows\n")
    import shutil

    shutil.rmtree(_tmp(), ignore_errors=True)  # the session's files (bad files, the tiny dataset, meshes, logs)


def test_zz_count_inputs():
    """Runs last in file order: the number of inputs tried, for the closing note."""
    out = ROOT / "build" / "fuzz-count.txt"
    out.parent.mkdir(exist_ok=True)
    out.write_text(f"profile {PROFILE}: {COUNT['inputs']} inputs tried ({COUNT['bad']} bad, {COUNT['valid']} valid) "
                   f"over {len(CASES)} rows\n")
    print(out.read_text())
    assert COUNT["inputs"] > 0 or os.environ.get("PYTEST_XDIST_WORKER")


# ============================================================================ hand-written refusals (issue 18, from the sim tests)
# The calls a user reported, and one per public sim callable: each error names the argument, before any simulation
# runs. One bad-input suite: the table above draws the mistakes, these are the ones people made.
import trimesh  # noqa: E402

from gradelib import sim, stats  # noqa: E402

CENTRE = sim.approach_frame([0, -0.015, 0], [0, 0.015, 0])  # the bar's middle, jaws across its width


@pytest.fixture(scope="module")
def bar():
    return _bar()  # the table's cached bar


def test_invalid_meshes_and_poses_give_clear_errors(bar):
    open_box = trimesh.creation.box((0.1, 0.1, 0.1))
    open_box.faces = open_box.faces[:-2]
    with pytest.raises(ValueError, match="obj must be watertight"):
        sim.sim_object(open_box)
    with pytest.raises(ValueError, match="mesh must be a trimesh"):
        sim.convex_parts("pawn.obj")
    with pytest.raises(ValueError, match="course object name"):
        sim.sim_object("teapot")
    with pytest.raises(ValueError, match="obj must be a trimesh"):
        sim.sim_object(42)
    with pytest.raises(ValueError, match="mass must be positive"):
        sim.sim_object("pawn", mass=-1)
    with pytest.raises(ValueError, match="grasp_pose must be a 4x4"):
        sim.run_trial(bar, np.eye(3))
    skew = CENTRE.copy()
    skew[:3, :3] *= 2
    with pytest.raises(ValueError, match="grasp_pose must be a rigid transform"):
        sim.run_trial(bar, skew)
    with pytest.raises(ValueError, match="grasp_pose must be finite"):
        sim.run_trial(bar, np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match="friction must be non-negative"):
        sim.run_trial(bar, CENTRE, friction=-0.1)
    with pytest.raises(ValueError, match="grip_force must be positive"):
        sim.run_trial(bar, CENTRE, grip_force=0.0)
    with pytest.raises(ValueError, match="noise.position"):
        sim.TrialNoise(position=-1)
    with pytest.raises(ValueError, match="tip must be"):
        sim.Gripper(tip="suction")
    with pytest.raises(ValueError, match="patch_radius must be positive"):
        sim.Gripper(patch_radius=-1.0)
    with pytest.raises(ValueError, match="impratio must be positive"):
        sim.Settings(impratio=-1.0)
    with pytest.raises(TypeError, match="noslip_iterations must be an integer"):
        sim.Settings(noslip_iterations=2.5)
    with pytest.raises(TypeError, match="friction must be numeric"):
        sim.run_trial(bar, CENTRE, friction="0.5")
    with pytest.raises(ValueError, match="noise must be a TrialNoise"):
        sim.run_trial(bar, CENTRE, noise=0.1)
    with pytest.raises(ValueError, match="cone must be"):
        sim.Settings(cone="round")
    with pytest.raises(ValueError, match="approach must not be parallel"):
        sim.approach_frame([0, 0, 0], [0, 0, 0.01])
    with pytest.raises(ValueError, match="tol must be positive"):
        sim.friction_threshold(bar, CENTRE, tol=0.0)
    with pytest.raises(ValueError, match=r"grasp_poses must have shape \(K, 4, 4\)"):
        sim.run_trials(bar, CENTRE)


def test_bad_approach_arguments_give_clear_errors(bar):
    for value in (-0.1, np.nan, np.inf, "0.1", True, None):
        with pytest.raises(ValueError, match="^approach must be"):
            sim.run_trial(bar, CENTRE, approach=value)
    for value in (0.0, -0.1, np.inf, np.nan, "fast", False):
        with pytest.raises(ValueError, match="^approach_speed must be"):
            sim.run_trial(bar, CENTRE, approach=0.1, approach_speed=value)
    with pytest.raises(ValueError, match="at most 100000 steps"):
        sim.run_trial(bar, CENTRE, approach=1.0, approach_speed=0.001)  # 500,000 steps of 2 ms
    with pytest.raises(ValueError, match="approach must be"):
        sim.lab_trials(repeats=1, approach=-1.0)


# ----------------------------------------------------------------------------- bad input (issue 18)
def test_issue_18_examples_give_clear_errors(bar):
    import time

    start = time.perf_counter()
    with pytest.raises(ValueError, match="timestep"):
        sim.run_trial(bar, CENTRE, settings=sim.Settings(timestep=1e-9))  # 3e9 steps: refused before it starts
    for tol in (0, 1e-30, -1.0, np.nan, True):
        with pytest.raises(ValueError, match="tol"):
            sim.friction_threshold(bar, CENTRE, tol=tol)
    assert time.perf_counter() - start < 5
    with pytest.raises(ValueError, match="size"):
        sim.bar(size=(0.2, 0, 0.03))
    with pytest.raises(ValueError, match="table_friction"):
        sim.run_trial(bar, CENTRE, table_friction=-1)
    with pytest.raises(TypeError, match="tip_radius"):
        sim.Gripper(tip_radius=True)
    g = sim.Gripper(max_opening=np.float32(0.085), tip_radius=np.float64(0.005))
    assert type(g.max_opening) is float and g.max_opening == pytest.approx(0.085)
    assert sim.build_scene(bar, gripper=g).nbody == 6


BAD_CALLS = [
    (lambda b: sim.Settings(timestep=0.0), "timestep"), (lambda b: sim.Settings(condim=5), "condim"),
    (lambda b: sim.Settings(multiccd=1), "multiccd"), (lambda b: sim.Settings(integrator="rk4"), "integrator"),
    (lambda b: sim.Gripper(max_opening=5.0), "max_opening"), (lambda b: sim.Gripper(tip=None), "tip"),
    (lambda b: sim.TrialNoise(rotation=np.nan), "rotation"), (lambda b: sim.TrialNoise(friction="big"), "friction"),
    (lambda b: sim.SimObject("x", b.mesh, (), 1.0, np.zeros(3), np.eye(3), 0.0), "parts"),
    (lambda b: sim.SimObject("x", "bar", b.parts, 1.0, np.zeros(3), np.eye(3), 0.0), "mesh"),
    (lambda b: sim.SimObject("x", b.mesh, b.parts, 1.0, np.zeros(3), -np.eye(3), 0.0), "inertia"),
    (lambda b: sim.Gripper().gamma(np.nan), "friction"), (lambda b: sim.Trial(False, "missed", np.nan, 0, 0, 0, 0.5), "slip"),
    (lambda b: sim.Trial(False, "missed", 0, 0, 0, 2.5, 0.5), "contacts"), (lambda b: sim.grasp_study([3]), "objects"),
    (lambda b: sim.lab_trials(objects=("teapot",)), "objects"), (lambda b: sim.convex_parts(b.mesh, cache_dir=3), "cache_dir"),
    (lambda b: sim.Trial(True, "dropped", 0, 0, 0, 0, 0.5), "success"), (lambda b: sim.Trial(False, "oops", 0, 0, 0, 0, 0.5), "reason"),
    (lambda b: sim.convex_parts(b.mesh, threshold=0), "threshold"), (lambda b: sim.parts_cover(b.mesh, []), "parts"),
    (lambda b: sim.parts_cover(b.mesh, b.parts, samples=-1), "samples"), (lambda b: sim.sim_object("pawn", decompose="no"), "decompose"),
    (lambda b: sim.sim_object("pawn", mass=np.inf), "mass"), (lambda b: sim.bar(mass=0), "mass"),
    (lambda b: sim.approach_frame([0, 0, 0], [0, 0.01, 0], approach=(0, 0, 0)), "approach"),
    (lambda b: sim.build_scene(b, table_friction=-0.5), "table_friction"), (lambda b: sim.build_scene(b, gripper="pad"), "gripper"),
    (lambda b: sim.pose_collides(b, CENTRE, settings=None), "settings"), (lambda b: sim.run_trial(b, CENTRE, seed=-1), "seed"),
    (lambda b: sim.run_trial(b, CENTRE, lift=5.0), "lift"), (lambda b: sim.run_trial(b, CENTRE, method="turbo"), "method"),
    (lambda b: sim.run_trial(b, CENTRE, slip_limit=np.nan), "slip_limit"), (lambda b: sim.run_trials(b, [CENTRE], repeats=0), "repeats"),
    (lambda b: sim.run_trials(b, [CENTRE], workers=0), "workers"), (lambda b: sim.contact_offsets(b, CENTRE), "grasp_poses"),
    (lambda b: sim.friction_threshold(b, CENTRE, hi=-1.0), "hi"), (lambda b: sim.candidate_grasps(b, count=0), "count"),
    (lambda b: sim.candidate_grasps(b, width=(0.05, 0.01)), "width"), (lambda b: sim.grasp_study("pawn"), "objects"),
    (lambda b: sim.grasp_study(["box"], noise=None), "noise"), (lambda b: sim.rerun([{"object": "box"}]), "rows"),
    (lambda b: sim.lab_trials(repeats=1.5), "repeats"), (lambda b: sim.lab_trials(objects="pawn"), "objects"),
    (lambda b: sim.metric_aucs([], ["force_closure"]), "rows"),
    (lambda b: sim.metric_aucs([{"object": "a", "outcomes": [True]}], ["teapot"]), "names"),
    (lambda b: sim.per_object_aucs([{"object": "a", "outcomes": [True], "force_closure": 1.0}], ["force_closure"], resamples=0), "resamples"),
    (lambda b: stats.rank_agreement([1, 2, 3], [1, 2, 3], seed=-2), "seed"),
    (lambda b: sim.rerun([{"object": "box", "grasp": 0, "seed": 0, "pose": CENTRE}], method="quick"), "method"),
    (lambda b: sim.grasp_study(["box"], method=None), "method"), (lambda b: sim.lab_trials(method=1), "method"),
]


@pytest.mark.parametrize("call, name", BAD_CALLS, ids=[f"{i}-{n}" for i, (_, n) in enumerate(BAD_CALLS)])
def test_every_public_callable_names_the_bad_argument(bar, call, name):
    """Each call users made wrong, at least one per sim function the lessons call (the table above covers every name of
    sim.__all__), checks its arguments at the boundary: a ValueError or
    TypeError whose message names the argument the caller passed, before any simulation runs."""
    with pytest.raises((ValueError, TypeError)) as info:
        call(bar)
    assert name in str(info.value), str(info.value)

