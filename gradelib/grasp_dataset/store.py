"""The grasp dataset's files: shards, manifest and log written atomically and verified on reading, and the software
fingerprint a build records (which gradelib modules, data files and library versions a shard's numbers depend on).

Part of :mod:`gradelib.grasp_dataset`; taught in lesson 12.
"""

from __future__ import annotations

import ast
import hashlib
import json
import os
import platform
import zipfile
import zlib
from pathlib import Path

import numpy as np

from .objects import FORMAT, LOG, MANIFEST
from .shard import COLUMNS, _kill_point


# ----------------------------------------------------------------------------- files
class CorruptShardError(ValueError):
    """A shard is missing, cannot be read, or its bytes do not match the sha256 its manifest records.

    :func:`load_dataset` refuses such a dataset; a rerun of :func:`build_dataset` repairs it (the
    shard is dropped from the manifest and the log and computed again)."""


class OtherParametersError(ValueError):
    """:func:`build_dataset` was asked to resume a dataset that was built with other parameters or objects."""


class OtherSoftwareError(OtherParametersError):
    """:func:`build_dataset` was asked to resume a dataset built under another software fingerprint (the
    gradelib modules that compute shards, the data files they read, the numerical libraries' versions;
    the manifest's ``software``), or one whose manifest predates the fingerprint.

    ``changes`` lists what differs, e.g. ``["module gradelib/sim/engine.py changed", "numpy 2.1.0 -> 2.2.0"]``.
    ``allow_other_fingerprint=True`` resumes anyway and records the mix in the manifest."""

    def __init__(self, message: str, changes=()):
        super().__init__(message)
        self.changes = list(changes)


class _DamagedFileError(ValueError):
    """A manifest or log that cannot be read as one (``what``: the problem, without advice)."""

    def __init__(self, what: str, advice: str):
        super().__init__(f"{what}; {advice}")
        self.what = what


_REPAIR = "rerun build_dataset with the same parameters: it repairs the dataset"




def _sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _shard_name(index: int) -> str:
    return f"shard-{index:05d}.npz"


def _fsync_dir(folder: Path):
    """Make a rename or a new file in ``folder`` durable (a no-op where directories cannot be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


_TEMPORARIES = (".shard-*.npz.tmp-*", f".{MANIFEST}.tmp-*", f".{LOG}.tmp-*")


def _write_atomic(path: Path, data: bytes, point: str | None = None):
    """Write ``data`` to a temporary file in the same folder, fsync it, rename it over ``path`` and fsync
    the folder: a reader (or a rerun after a kill) sees the old file or the whole new one, never a part."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(tmp, "wb") as fh:
        if point:
            fh.write(data[:len(data) // 2])
            fh.flush()
            _kill_point(point)
            fh.write(data[len(data) // 2:])
        else:
            fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


def _log_problem(entry) -> str | None:
    """Why a parsed log line is not a log entry the readers accept (None: it is one)."""
    if not isinstance(entry, dict):
        return f"holds a JSON {type(entry).__name__}, not a log entry (an object)"
    if "shard" in entry and (not isinstance(entry["shard"], str) or not _is_done_record(entry)):
        return f"the entry of shard {entry['shard']!r} must have a sha256 string and a rows count, got {entry!r:.60}"
    return None


def _read_log(out: Path) -> list:
    """Complete lines of ``log.jsonl`` (a line cut short by a kill is ignored).

    The writer writes ASCII JSON objects, one a line: bytes that are not UTF-8 (another encoding,
    garbage) or a line holding JSON that is not an object raise ``ValueError`` naming the file and
    line (:func:`build_dataset` repairs such a log: :func:`_repair_log`).
    """
    path = out / LOG
    if not path.is_file():
        return []
    entries = []
    for number, raw in enumerate(path.read_bytes().splitlines(), start=1):
        try:
            line = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise _DamagedFileError(f"{path} line {number} is not UTF-8 text ({exc.reason} at byte {exc.start}): "
                                    "not a dataset log", _REPAIR + " (it rewrites the log without the damaged lines)") from None
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            continue
        if not isinstance(entry, dict):
            raise _DamagedFileError(f"{path} line {number} holds a JSON {type(entry).__name__}, not a log entry (an object)",
                                    _REPAIR + " (it rewrites the log without the damaged lines)")
        entries.append(entry)
    return entries


def _repair_log(out: Path) -> list:
    """Rewrite a damaged ``log.jsonl`` (atomically) without its damaged lines: a last line cut short by a
    kill, lines that are not UTF-8 JSON objects, shard entries without a sha256 and a rows count.
    Returns the console lines saying what was dropped (none for an intact log). The shards only a
    dropped line recorded are then unlogged files: :func:`build_dataset` verifies and adopts them,
    or computes them again."""
    path = out / LOG
    if not path.is_file():
        return []
    raw = path.read_bytes()
    lines = raw.split(b"\n")
    cut = lines.pop()  # b"" when the log ends with a newline (always, unless a kill cut the last line)
    keep, problems = [], []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            problem = _log_problem(json.loads(line.decode("utf-8")))
        except UnicodeDecodeError:
            problem = "is not UTF-8 text"
        except json.JSONDecodeError:
            problem = "is not JSON"
        if problem:
            problems.append(f"line {number} {problem}")
        else:
            keep.append(line + b"\n")
    if cut:
        problems.append(f"line {len(lines) + 1} is incomplete (cut short by a kill)")
    if not problems and not cut and len(keep) == len(lines):
        return []
    _write_atomic(path, b"".join(keep), point="log-write")
    shown = "; ".join(problems[:3]) + (f"; and {len(problems) - 3} more" if len(problems) > 3 else "")
    return [f"{path}: dropped {len(problems)} damaged line(s) ({shown}); the shards they recorded are checked "
            "against their files"] if problems else []


def _drop_from_log(out: Path, names):
    """Rewrite ``log.jsonl`` (atomically) without the entries of the shards ``names``."""
    path = out / LOG
    if not path.is_file():
        return
    names = set(names)
    lines = path.read_bytes().splitlines(keepends=True)

    def shard(line):
        try:
            return json.loads(line).get("shard")
        except (ValueError, AttributeError):  # _repair_log ran first: every line is an entry
            return None

    keep = [line for line in lines if shard(line) not in names]
    if len(keep) != len(lines):
        _write_atomic(path, b"".join(keep), point="log-write")


def _append_log(out: Path, entry: dict):
    line = (json.dumps(entry, sort_keys=True) + "\n").encode()
    new = not (out / LOG).exists()
    with open(out / LOG, "ab") as fh:
        fh.write(line[:len(line) // 2])
        fh.flush()
        _kill_point("log-append")
        fh.write(line[len(line) // 2:])
        fh.flush()
        os.fsync(fh.fileno())
    if new:
        _fsync_dir(out)


def _read_manifest(out: Path) -> dict:
    path = out / MANIFEST
    advice = _REPAIR + " (it sets the damaged manifest aside and rebuilds it from the log and the shards)"
    try:
        manifest = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _DamagedFileError(f"{path} is not a readable dataset manifest: {exc}", advice) from None
    if isinstance(manifest, dict) and isinstance(manifest.get("format"), str) and manifest["format"] != FORMAT:
        raise ValueError(f"{path} is not a {FORMAT} manifest (its format is {manifest['format']!r:.40}): "
                         "not a grasp dataset; use another folder")
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise _DamagedFileError(f"{path} is not a {FORMAT} manifest (no format entry)", advice)
    _check_manifest(path, manifest, advice)
    manifest.setdefault("done", {})
    _catch_up(out, manifest)
    return manifest


def _catch_up(out: Path, manifest: dict):
    """Add to ``manifest["done"]`` the shards the log records and the manifest does not (the shards
    written after the manifest was last saved); only entries of the manifest's parameter fingerprint."""
    done = manifest["done"]
    base = (manifest.get("software") or {}).get("digest")
    for entry in _read_log(out):
        if entry.get("fingerprint") == manifest["fingerprint"] and entry.get("shard") not in (None, *done):
            problem = _log_problem(entry)
            if problem:  # the manifest's records are checked by _check_manifest, the log's here
                raise _DamagedFileError(f"{out / LOG}: {problem}; not a dataset log",
                                        _REPAIR + " (it rewrites the log without the damaged lines)")
            record = {k: entry[k] for k in ("sha256", "rows", "seconds", "run") if k in entry}
            if "software" in entry and entry["software"] != base:
                record["software"] = entry["software"]
            done[entry["shard"]] = record


def _is_done_record(r) -> bool:
    """A shard's record in the manifest's ``done`` (or its log entry): a sha256 string and a rows count."""
    return isinstance(r, dict) and isinstance(r.get("sha256"), str) and isinstance(r.get("rows"), int) \
        and not isinstance(r.get("rows"), bool)


_MANIFEST_TYPES = {"fingerprint": str, "parameters": dict, "objects": list, "shards": list}


def _check_manifest(path: Path, manifest: dict, advice: str = _REPAIR):
    """Raise ``ValueError`` naming ``path`` when a key the readers use is missing or of the wrong type."""
    def bad(what):
        raise _DamagedFileError(f"{path} is a damaged dataset manifest: {what}", advice)

    for key, kind in _MANIFEST_TYPES.items():
        if key not in manifest:
            bad(f"the key {key!r} is missing")
        if not isinstance(manifest[key], kind):
            bad(f"{key!r} must be a {kind.__name__}, got {type(manifest[key]).__name__}")
    if not isinstance(manifest.get("done", {}), dict):
        bad(f"'done' must be a dict, got {type(manifest['done']).__name__}")
    for s in manifest["shards"]:
        if not isinstance(s, dict) or not isinstance(s.get("file"), str) or not isinstance(s.get("objects"), list):
            bad(f"every entry of 'shards' must be {{'file': name, 'objects': [ids]}}, got {s!r:.60}")
    for d in manifest["objects"]:
        if not isinstance(d, dict) or not {"object_id", "kind", "params", "seed"} <= set(d):
            bad(f"every entry of 'objects' must have object_id, kind, params and seed, got {d!r:.60}")
    for name, r in manifest.get("done", {}).items():
        if not _is_done_record(r):
            bad(f"the record of {name} in 'done' must have a sha256 string and a rows count, got {r!r:.60}")
    R = manifest["parameters"].get("repeats")
    if isinstance(R, bool) or not isinstance(R, int) or R < 1:
        bad(f"parameters.repeats must be a positive count, got {R!r:.60}")
    software = manifest.get("software", {})
    if not isinstance(software, dict) or not isinstance(software.get("digest", ""), (str, type(None))):
        bad(f"'software' must be a dict with a digest, got {software!r:.60}")
    other = manifest.get("other_software", [])
    if not isinstance(other, list) or not all(isinstance(e, dict) and isinstance(e.get("digest"), (str, type(None)))
                                              and isinstance(e.get("runs", []), list) for e in other):
        bad(f"'other_software' must be a list of records with a digest, got {other!r:.60}")


_SHARD_ADVICE = "rerun build_dataset with the same parameters: it drops the shard and computes it again"


def _corrupt(path: Path, reason: str) -> CorruptShardError:
    """A :class:`CorruptShardError` naming the shard, with ``reason`` (what is wrong, no advice) as an attribute."""
    exc = CorruptShardError(f"{path.name} in {path.parent} {reason}; {_SHARD_ADVICE}")
    exc.reason = reason
    return exc


def _shard_arrays(path: Path, keys=None, prefix: str = "") -> dict:
    """Arrays ``keys`` (default: every member starting with ``prefix``) of a shard; any reading problem
    (not a zip, truncated, a member missing or unreadable) raises :class:`CorruptShardError` naming the shard."""
    try:
        with np.load(path, allow_pickle=False) as z:
            files = z.files
            wanted = [k for k in files if k.startswith(prefix)] if keys is None else list(keys)
            missing = [k for k in wanted if k not in files]
            if missing:
                raise _corrupt(path, f"lacks the array(s) {missing[:5]}")
            return {k: z[k] for k in wanted}
    except CorruptShardError:
        raise
    except Exception as exc:  # BadZipFile, zlib.error, EOFError, numpy's format errors, an .npy instead of an .npz
        raise _corrupt(path, f"is not a readable shard ({type(exc).__name__}: {exc})") from None


def _shard_problem(path: Path, record: dict) -> str | None:
    """Why the shard at ``path`` is not the one ``record`` describes (None: it is), by its sha256."""
    if not path.is_file():
        return "is missing (the manifest records it as written)"
    digest = _sha256(path)
    if digest != record["sha256"]:
        return f"is corrupted: sha256 {digest[:12]}... does not match the manifest's {record['sha256'][:12]}..."
    return None


def _check_shard(path: Path, record: dict):
    """Raise :class:`CorruptShardError` naming the shard when its bytes do not match ``record``."""
    problem = _shard_problem(path, record)
    if problem:
        raise _corrupt(path, problem)


class _ForeignShardError(CorruptShardError):
    """A readable shard file that is not shard ``index`` of this dataset (a build never deletes one it did
    not record); ``other_parameters``: it is that shard of a dataset with other parameters."""

    other_parameters = False


def _verify_shard(path: Path, index: int, fingerprint: str) -> dict:
    """The meta of the shard file at ``path`` after checking all of it: a zip whose every member passes its
    CRC, every column and both arrays of every convex part present, and a meta naming shard ``index``
    of the dataset with parameter fingerprint ``fingerprint`` (else :class:`_ForeignShardError`).
    Anything else raises :class:`CorruptShardError` with the ``reason``."""
    try:
        with zipfile.ZipFile(path) as zf:
            bad = zf.testzip()  # reads and CRC-checks every member
            names = set(zf.namelist())
    except Exception as exc:  # BadZipFile, zlib.error, EOFError, OSError
        raise _corrupt(path, f"is not a readable shard ({type(exc).__name__}: {exc})") from None
    if bad is not None:
        raise _corrupt(path, f"is not a readable shard (member {bad} fails its CRC)")
    missing = [c for c in (*COLUMNS, "meta") if f"{c}.npy" not in names]
    if missing:
        raise _corrupt(path, f"lacks the array(s) {missing[:5]}")
    meta = _shard_arrays(path, ["meta"])["meta"]
    try:
        meta = json.loads(str(meta))
    except ValueError:
        meta = None
    if not isinstance(meta, dict):
        raise _ForeignShardError(f"{path.name} in {path.parent} is not a shard of this dataset (its meta is not a JSON "
                                 "record); use another out_dir or delete it")
    if meta.get("fingerprint") != fingerprint or meta.get("shard") != index \
            or isinstance(meta.get("rows"), bool) or not isinstance(meta.get("rows"), int):
        exc = _ForeignShardError(f"{path.name} in {path.parent} is not a shard of this dataset (its meta names other "
                                 "parameters or another shard); use another out_dir or delete it")
        exc.other_parameters = meta.get("shard") == index and meta.get("fingerprint") != fingerprint
        raise exc
    objects = meta.get("objects") if isinstance(meta.get("objects"), list) else []
    for oid in objects:
        v = {n for n in names if n.startswith(f"parts/{oid}/v")}
        f = {n for n in names if n.startswith(f"parts/{oid}/f")}
        if not v or {n.replace("/v", "/f", 1) for n in v} != f:
            raise _corrupt(path, f"lacks convex parts of object {oid}")
    return meta


def _adopt(path: Path, index: int, fingerprint: str, rebuilt: bool = False):
    """Record of a shard file that was renamed into place but never logged (the build was killed
    between the two): accepted when it is a whole shard of this dataset (:func:`_verify_shard`).
    A damaged file raises :class:`CorruptShardError` (the build computes it again); a readable file
    of another dataset or shard is refused (``OtherParametersError`` when the manifest was rebuilt,
    so the parameters the shards were built with are known from nowhere else)."""
    try:
        meta = _verify_shard(path, index, fingerprint)
    except _ForeignShardError as exc:
        if rebuilt and exc.other_parameters:
            raise OtherParametersError(f"{path.name} in {path.parent} was built with other parameters than this build's, "
                                       f"and the dataset's {MANIFEST} is damaged: rerun with the parameters the shards "
                                       "were built with, or use another out_dir") from None
        raise
    return {"sha256": _sha256(path), "rows": meta["rows"], "seconds": None, "run": None}


def _save_manifest(out: Path, manifest: dict):
    manifest = dict(manifest, complete=len(manifest["done"]) == len(manifest["shards"]))
    if manifest.get("other_software"):  # which shards each other fingerprint built (the rest: 'software')
        manifest["other_software"] = [dict(e, shards=sorted(n for n, r in manifest["done"].items()
                                                            if r.get("software") == e["digest"]))
                                      for e in manifest["other_software"]]
    _write_atomic(out / MANIFEST, (json.dumps(manifest, indent=1, sort_keys=True) + "\n").encode(), point="manifest-write")


# ----------------------------------------------------------------------------- software fingerprint
SOFTWARE_DISTRIBUTIONS = ("numpy", "scipy", "mujoco", "trimesh", "coacd", "shapely", "mapbox_earcut")
"""The installed distributions whose versions enter the software fingerprint: the numerical code a shard
runs (arrays and linear algebra, Qhull and the LPs, the simulator, meshes and their triangulation, the
convex decomposition)."""
SOFTWARE_DATA = ("convex_parts.npz", "lab/nozzle.ply", "lab/pawn.ply")
"""The data files (:func:`gradelib.shipped_data.data_dir`) a shard reads: the lab scans and their committed parts."""


def _module_file(root: Path, dotted: str) -> Path:
    """The source file of gradelib module ``dotted`` (``"sim.engine"``; a package's is its ``__init__.py``)."""
    path = root.joinpath(*dotted.split("."))
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


def _shard_modules() -> list:
    """Dotted names (below ``gradelib``) of the modules a shard's computation can import: the closure of this
    package's imports (module level and inside functions, relative or absolute; a submodule brings its
    packages' ``__init__``) over gradelib's source files. ``gradelib/__init__.py`` (the docstring and a version
    string) is not one."""
    root = Path(__file__).resolve().parents[1]
    here = Path(__file__).resolve().parent
    todo = [f"{here.name}.{p.stem}" if p.stem != "__init__" else here.name for p in sorted(here.glob("*.py"))
            if p.stem != "__main__"]  # the command line is not a shard's computation
    seen = set()
    while todo:
        name = todo.pop()
        path = _module_file(root, name)
        if not name or name in seen or not path.is_file():
            continue
        seen.add(name)
        parts = name.split(".")
        todo += [".".join(parts[:k]) for k in range(1, len(parts))]  # importing a.b runs a/__init__.py
        package = parts if path.name == "__init__.py" else parts[:-1]
        for node in ast.walk(ast.parse(path.read_bytes(), str(path))):
            if isinstance(node, ast.ImportFrom) and node.level >= 1:
                base = package[:len(package) - node.level + 1] + (node.module.split(".") if node.module else [])
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("gradelib."):
                base = node.module.split(".")[1:]
            elif isinstance(node, ast.Import):
                todo += [".".join(a.name.split(".")[1:]) for a in node.names if a.name.startswith("gradelib.")]
                continue
            else:
                continue
            todo += [".".join(base)] + [".".join(base + [a.name]) for a in node.names]  # a name may be a submodule
    return sorted(seen)


def _software() -> dict:
    """The software fingerprint of a build: ``{"digest", "modules", "data", "versions"}``: the sha256 of
    each gradelib module a shard's computation imports (:func:`_shard_modules`, their source files'
    bytes, as ``"gradelib/sim/engine.py"``), of each data file it reads (:data:`SOFTWARE_DATA`, None when
    absent), the versions of :data:`SOFTWARE_DISTRIBUTIONS` (None when not installed), Python's, the
    zlib that compresses the shards and the machine's architecture; ``digest`` hashes all of it."""
    from importlib import metadata

    from ..shipped_data import data_dir

    root = Path(__file__).resolve().parents[1]
    modules = {f"gradelib/{_module_file(root, m).relative_to(root).as_posix()}": hashlib.sha256(_module_file(root, m).read_bytes()).hexdigest()
               for m in _shard_modules()}
    data = {}
    for name in SOFTWARE_DATA:
        path = data_dir() / name
        data[name] = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None
    versions = {}
    for dist in SOFTWARE_DISTRIBUTIONS:
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist] = None
    versions.update(python=platform.python_version(), zlib=zlib.ZLIB_RUNTIME_VERSION, machine=platform.machine())
    body = {"modules": modules, "data": data, "versions": versions}
    return {"digest": hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest(), **body}


def _software_changes(old: dict, new: dict) -> list:
    """What differs from fingerprint ``old`` to ``new``, one phrase per entry (``"module gradelib/sim.py
    changed"``, ``"numpy 2.1.0 -> 2.2.0"``)."""
    if not old.get("digest"):
        return ["the software of the shards already written is unknown (a manifest written before gradelib "
                "recorded a build's software fingerprint)"]
    if not all(isinstance(old.get(k), dict) for k in ("modules", "data", "versions")):
        return [f"software fingerprint {old['digest'][:12]}... (its details are not recorded) -> {new['digest'][:12]}..."]
    changes = []
    for section, label in (("modules", "module"), ("data", "data file")):
        a, b = old[section], new[section]
        for k in sorted(set(a) | set(b)):
            if k not in a:
                changes.append(f"{label} {k} added")
            elif k not in b:
                changes.append(f"{label} {k} no longer used")
            elif a[k] != b[k]:
                changes.append(f"{label} {k} " + ("changed" if a[k] and b[k] else "missing" if a[k] else "now present"))
    a, b = old["versions"], new["versions"]
    changes += [f"{k} {a.get(k) or 'absent'} -> {b.get(k) or 'absent'}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    return changes or [f"software fingerprint {old['digest'][:12]}... -> {new['digest'][:12]}..."]


