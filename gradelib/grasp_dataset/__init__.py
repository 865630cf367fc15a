"""A grasp dataset built on Dask: objects, candidates, analytic metrics, robust force closure and
simulated lifts, written as verified shards.

Taught in lesson 12 (robust grasp planning at scale); the GQ-CNN of :mod:`gradelib.gqcnn` trains
on it. Conventions as in :mod:`gradelib.sim` and :mod:`gradelib.planning`: metres, kilograms,
seconds; every object has its own frame, standing on the table (``z = 0`` at its lowest point,
``+z`` up); a grasp pose is the grasp frame ``X_OG`` (``y`` the jaw axis from the first contact to
the second, ``z`` the approach direction, here straight down).

Pipeline (one task per shard, a shard being a group of ``shard_size`` objects):

1. **Objects** (:func:`make_objects`): the procedural course objects with randomised dimensions
   (``box``, ``cylinder``, ``bar``, ``pawn``, ``nozzle``, ``gear``) plus the lab report's two
   scanned meshes (``lab_pawn``, ``lab_nozzle``), each an :class:`ObjectSpec`. Collision
   geometry is convex by construction: boxes, bars and cylinders are convex; a pawn or nozzle (a
   solid of revolution whose profile rises monotonically) is the union of the frusta between
   consecutive profile points; a gear is the prism of the polygon through its root vertices plus
   one trapezoidal prism per tooth. The unions are exact (their volumes sum to the mesh's; a test
   checks it). The lab scans use :func:`gradelib.sim.convex_parts` (CoACD, committed for these
   meshes). Every shard stores the convex parts it simulated (:func:`load_parts`).
2. **Candidates** (:func:`gradelib.sim.candidate_grasps`): top-down parallel-jaw grasps whose open
   gripper clears the object and the table.
3. **Analytic metrics** (:func:`gradelib.metrics.two_finger_metrics`, the names of
   :data:`gradelib.metrics.METRICS`), with the fingers' friction and torsional length and
   robust force closure by Monte Carlo (``robust_samples`` samples, the trials' noise sizes).
4. **Simulated lifts** (:func:`gradelib.sim.run_trials`): ``repeats`` noisy MuJoCo trials each.

Determinism: object ``i`` of a dataset with seed ``s`` draws its dimensions from the seed
``(s, i, 0)`` and its candidates, Monte Carlo samples and trials from ``(s, i, 1)``
(:func:`object_seed`), never from the order in which workers finish; a shard's file is written
with fixed zip timestamps, so the same seed gives byte-identical shards (the same sha256) with 1,
2 or 200 workers, on the same software (MuJoCo, numpy, zlib) and processor family: floating
point can differ in the last bits across CPUs with other vector units, and a simulated trial
near a threshold can then flip.

Layout of ``out_dir``: ``shard-NNNNN.npz`` (the columns of :data:`COLUMNS` for that shard's
objects, their convex parts and a small JSON ``meta``), ``manifest.json`` (the parameters and
their ``fingerprint``, the ``software`` fingerprint, the object specs, the shard plan with each
finished shard's sha256, rows and compute seconds, the gradelib version) and ``log.jsonl`` (one
line per shard written, per run). The client writes every file (workers only compute and return
bytes), so workers need no shared file system. Shards and the manifest are written to a
temporary file in ``out_dir``, fsynced and renamed into place (atomic); a log line is appended
and fsynced after its shard is in place. Two builds of the same dataset, killed and rerun or not,
differ only in what is defined to vary: the compute seconds and run numbers of the manifest and
the log (a shard adopted after a kill has no seconds; the log marks adopted and restored entries);
the shards and everything else are byte-identical.

Kill a build at any moment and rerun it: the rerun removes the killed run's temporaries, verifies
the finished shards (sha256, every member's CRC, the meta) and computes only the missing ones. It
also repairs damage, saying so on stderr, one line per repair: a shard that is missing or
damaged is dropped from the manifest and the log and computed again; a damaged log is rewritten
without its damaged lines; a damaged or lost manifest is rebuilt from the build's parameters, the
log and the shard files (a damaged one is kept as ``manifest.json.damaged``). :func:`load_dataset`
refuses a damaged dataset, naming the files. Run one build per ``out_dir`` at a time (two
concurrent builds of one directory are not locked against each other).

Software fingerprint: the manifest's ``software`` holds the sha256 of the source of every gradelib
module a shard's computation imports (``grasp_dataset``, ``sim``, ``stats``, ``metrics``, ``planning``,
``closure``, ``geometry``, ``socp``, ``shipped_data``, ``validation``, with their submodules and each package's
``__init__``: found from the imports, so a new one counts), of the data files it reads (the lab scans and their convex parts), the versions
of numpy, scipy, MuJoCo, trimesh, CoACD, shapely and mapbox_earcut, Python's, zlib's and the
machine's architecture, and a ``digest`` of all of it. Resuming under another fingerprint raises
:class:`OtherSoftwareError` naming what changed, unless ``allow_other_fingerprint=True``
(``--allow-other-fingerprint``): then ``other_software`` records each other fingerprint, the
runs and the shards it built, and those shards' records carry its digest. Dask workers whose
fingerprint differs from the client's are refused.

Running it::

    python -m gradelib.grasp_dataset build data_out --objects 200 --grasps 20 --seed 0 --workers 2

starts a local Dask cluster (2 worker processes, one thread each) and closes it at the end. On
any other cluster start a scheduler and workers (each machine with this repository's environment
and ``gradelib`` installed), then pass the scheduler's address; nothing else changes::

    dask scheduler                                      # prints tcp://<host>:8786
    dask worker tcp://<host>:8786 --nworkers 2 --nthreads 1   # on every worker machine
    python -m gradelib.grasp_dataset build data_out --objects 10000 --grasps 20 --seed 0 --scheduler tcp://<host>:8786

In Python: ``build_dataset(out_dir, objects=200, grasps_per_object=20, repeats=5)``, then
``columns, specs = load_dataset(out_dir)``.
"""

# The package, bottom to top: ``objects`` <- ``shard`` (columns, one shard computed) <- ``store`` (files, the
# software fingerprint) <- ``build`` (the Dask build, loading, the command line).
from . import objects  # noqa: F401
from . import shard  # noqa: F401
from . import store  # noqa: F401
from . import build  # noqa: F401
from .objects import DENSITY, FORMAT, FORMAT_VERSION, KINDS, LAB_KINDS, LAB_MASS, LOG, MANIFEST, ObjectSpec, PROCEDURAL_KINDS, SECTIONS, make_objects, object_seed, sim_object  # noqa: F401
from .shard import COLUMNS, DEFAULTS, KILL_ENV  # noqa: F401
from .store import CorruptShardError, OtherParametersError, OtherSoftwareError, SOFTWARE_DATA, SOFTWARE_DISTRIBUTIONS  # noqa: F401
from .build import build_dataset, dataset_costs, load_dataset, load_parts, main  # noqa: F401

__all__ = ["KINDS", "PROCEDURAL_KINDS", "LAB_KINDS", "DENSITY", "LAB_MASS", "ObjectSpec", "make_objects", "object_seed", "sim_object", "COLUMNS", "DEFAULTS", "CorruptShardError", "OtherParametersError", "OtherSoftwareError", "build_dataset", "load_dataset", "load_parts", "dataset_costs", "main"]
