"""``rocklab validate all``: every committed validation figure, re-rendered and compared (issue 15).

The runner lives beside the manifest it reads because it only makes sense in a checkout (the
reports, their raw files and the scripts that render them are not installed with rocklab); the
command (:mod:`rocklab.cli.validate`) loads it from the checkout holding the current folder.

The manifest (``validation/manifest.yaml``) has one entry per committed report: its ``outputs``,
the committed ``raw`` files it is made from, the ``render`` command that re-writes the outputs
from those raw files without new computation, optionally a ``fresh`` command per size that
recomputes and compares against the committed raw file within a stated ``tolerance``, and a
``status``: ``rendered`` (the render reproduces the committed outputs), ``fresh_only`` (only a
new computation can reproduce it), ``prose`` (a guide that holds no measured figure: checked
for figures with a physical unit or a percentage, ``allow`` listing the design values it may
state) or ``no_raw`` (no raw file behind it; ``reason`` says why).

:func:`run` re-renders each ``rendered`` entry in the repository itself (cwd = the repository
root, ``python`` = :data:`sys.executable`), compares the fresh bytes with the committed ones and
ALWAYS puts the committed bytes back (in a ``finally``, also on errors, Ctrl-C and SIGTERM), so a
check never loses or changes a committed file. Only the standard library and PyYAML are imported
here, and only when a command runs, so ``rocklab --help`` stays fast.

Entry fields (see the manifest's header comment for the full description):

``name``, ``status``, ``outputs``, ``raw``, ``render``, ``also_writes`` (files the render writes
as well, e.g. figures: restored, not compared), ``volatile`` (regular expressions; the matched
text is masked on both sides before comparing, for text that names the commit a render ran
on), ``json_rtol`` (JSON outputs are also accepted when every number agrees within this
relative tolerance: last-digit noise of a linear-algebra library), ``mode: embedded`` (the
render prints tables to stdout; each of its blank-line separated blocks must appear verbatim
in the first output, the rest of which is prose), ``fresh`` (``{size: {command, cost}}``;
``{out}`` in the command is a fresh temporary folder), ``tolerance`` (what the fresh command
compares within; without it the fresh command is documentation only), ``requires`` (programs
the fresh command needs, e.g. ``$ROCKLAB_YADE:yade``: the variable's value, else ``yade``;
missing: SKIP, or ERROR when ``$CI`` is set), ``timeout_s``, ``reason``, ``allow`` (``prose``:
the figures the text may state, e.g. a design's confinements).
"""
from __future__ import annotations

import dataclasses
import difflib
import json
import math
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable, Iterable

STATUSES = ("rendered", "fresh_only", "prose", "no_raw")
SIZES = ("ci", "full")
MODES = ("exact", "embedded")
DEFAULT_MANIFEST = Path("validation") / "manifest.yaml"
DEFAULT_TIMEOUT_S = 900
_FIELDS = {"name", "status", "outputs", "raw", "render", "also_writes", "volatile", "json_rtol",
           "mode", "fresh", "tolerance", "requires", "timeout_s", "reason", "notes", "allow"}
#: what a ``prose`` entry may not hold outside code: a number with a unit of a measurement or a
#: percentage (``12.3 %``, ``151.7 MPa``, ``33 min``, ``1.5x``); design values go in ``allow``
PROSE_FIGURE = re.compile(r"(?<![\w.])[-−+]?\d+(?:[.,]\d+)?\s?(?:%|MPa|GPa|kN|M/s|ms\b|s\b|"
                          r"min\b|h\b|x\b|×(?!\s?\d)|°)")
_MASK = "<volatile>"


NO_VALUE = object()


class ManifestError(ValueError):
    """A missing or malformed manifest: ``file``, ``field`` and ``value`` name the problem
    (``value`` is :data:`NO_VALUE` when there is none to show)."""

    def __init__(self, message: str, *, file: Any, field: str | None = None,
                 value: Any = NO_VALUE):
        self.file, self.field, self.value, self.message = file, field, value, message
        super().__init__(f"{file}: {field + ': ' if field else ''}{message}"
                         + ("" if value is NO_VALUE else f" (got {value!r})"))


@dataclasses.dataclass
class Entry:
    """One report of the manifest (paths repo-relative, as written)."""

    name: str
    status: str
    outputs: list[str]
    raw: list[str]
    render: str | None = None
    also_writes: list[str] = dataclasses.field(default_factory=list)
    volatile: list[str] = dataclasses.field(default_factory=list)
    json_rtol: float | None = None
    mode: str = "exact"
    fresh: dict[str, dict] = dataclasses.field(default_factory=dict)
    tolerance: str | None = None
    requires: list[str] = dataclasses.field(default_factory=list)
    timeout_s: float = DEFAULT_TIMEOUT_S
    reason: str | None = None
    allow: list[str] = dataclasses.field(default_factory=list)

    def raw_files(self, root: Path) -> list[str]:
        """The raw paths that are files (a fresh run writes to ``{out}``, never into them)."""
        return [r for r in self.raw if (root / r).is_file()]


@dataclasses.dataclass
class Manifest:
    path: Path
    root: Path
    entries: list[Entry]

    def names(self) -> list[str]:
        return [e.name for e in self.entries]


@dataclasses.dataclass
class Outcome:
    """What one check of one entry found. ``state``: ok, STALE, ERROR, NO RAW, FAIL (a fresh run
    out of tolerance), SKIP (a fresh run's program is missing), FRESH ONLY (listed with the
    command that recomputes it and its cost)."""

    name: str
    kind: str  # render | fresh | listed
    state: str
    detail: str = ""
    seconds: float = 0.0

    @property
    def bad(self) -> bool:
        return self.state in ("STALE", "ERROR", "FAIL")


# ------------------------------------------------------------------ loading and validation

def _str_list(raw: dict, key: str, where: str, file: Path, required: bool = False) -> list[str]:
    v = raw.get(key)
    if v is None:
        if required:
            raise ManifestError("missing", file=file, field=f"{where}.{key}")
        return []
    if isinstance(v, str):
        v = [v]
    if not isinstance(v, list) or not all(isinstance(x, str) and x for x in v):
        raise ManifestError("must be a list of strings", file=file, field=f"{where}.{key}", value=v)
    return v


def _rel_path(p: str, field: str, file: Path, root: Path, must_exist: bool) -> None:
    pp = Path(p)
    if pp.is_absolute() or ".." in pp.parts:
        raise ManifestError("must be a path relative to the repository root, inside it",
                            file=file, field=field, value=p)
    if must_exist and not (root / pp).exists():
        raise ManifestError("does not exist", file=file, field=field, value=p)


def load(path: Path | str | None = None, *, root: Path | str | None = None) -> Manifest:
    """Read and check a manifest; :class:`ManifestError` names the file, field and value.

    ``root`` (the folder the repo-relative paths and commands are relative to) defaults to the
    folder that holds the manifest's ``validation/`` folder, i.e. ``path/../..``.
    """
    import yaml

    path = Path(path) if path is not None else DEFAULT_MANIFEST
    if not path.is_file():
        raise ManifestError("manifest not found", file=path)
    root = Path(root) if root is not None else path.resolve().parent.parent
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ManifestError(f"not readable YAML: {exc}".splitlines()[0], file=path) from None
    if not isinstance(doc, dict) or not isinstance(doc.get("entries"), list):
        raise ManifestError("must be a mapping with a list 'entries'", file=path, field="entries",
                            value=doc if not isinstance(doc, dict) else doc.get("entries"))
    entries, seen = [], set()
    for i, raw in enumerate(doc["entries"]):
        where = f"entries[{i}]"
        if not isinstance(raw, dict):
            raise ManifestError("must be a mapping", file=path, field=where, value=raw)
        name = raw.get("name")
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]+", name or ""):
            raise ManifestError("must be a name of letters, digits, '_', '-', '.'", file=path,
                                field=f"{where}.name", value=name)
        where = f"entries[{i}] ({name})"
        if name in seen:
            raise ManifestError("duplicate name", file=path, field=f"{where}.name", value=name)
        seen.add(name)
        unknown = sorted(set(raw) - _FIELDS)
        if unknown:
            raise ManifestError(f"unknown field (known: {', '.join(sorted(_FIELDS))})", file=path,
                                field=f"{where}.{unknown[0]}", value=unknown[0])
        status = raw.get("status")
        if status not in STATUSES:
            raise ManifestError(f"must be one of {', '.join(STATUSES)}", file=path,
                                field=f"{where}.status", value=status)
        outputs = _str_list(raw, "outputs", where, path, required=True)
        raws = _str_list(raw, "raw", where, path, required=status not in ("no_raw", "prose"))
        also = _str_list(raw, "also_writes", where, path)
        for key, items, exist in (("outputs", outputs, True), ("raw", raws, True),
                                  ("also_writes", also, False)):
            for p in items:
                _rel_path(p, f"{where}.{key}", path, root, exist)
        render = raw.get("render")
        if status == "rendered" and not (isinstance(render, str) and render.strip()):
            raise ManifestError("a 'rendered' entry needs a render command", file=path,
                                field=f"{where}.render", value=render)
        if render is not None and not isinstance(render, str):
            raise ManifestError("must be a command line", file=path, field=f"{where}.render",
                                value=render)
        reason = raw.get("reason")
        if status == "no_raw" and not (isinstance(reason, str) and reason.strip()):
            raise ManifestError("a 'no_raw' entry needs a one-line reason", file=path,
                                field=f"{where}.reason", value=reason)
        volatile = _str_list(raw, "volatile", where, path)
        for v in volatile:
            try:
                re.compile(v)
            except re.error as exc:
                raise ManifestError(f"not a regular expression: {exc}", file=path,
                                    field=f"{where}.volatile", value=v) from None
        rtol = raw.get("json_rtol")
        if rtol is not None and (not isinstance(rtol, (int, float)) or isinstance(rtol, bool)
                                 or not 0 <= rtol < 1e-3):
            raise ManifestError("must be a relative tolerance in [0, 1e-3)", file=path,
                                field=f"{where}.json_rtol", value=rtol)
        mode = raw.get("mode", "exact")
        if mode not in MODES:
            raise ManifestError(f"must be one of {', '.join(MODES)}", file=path,
                                field=f"{where}.mode", value=mode)
        fresh = raw.get("fresh") or {}
        if not isinstance(fresh, dict):
            raise ManifestError("must map a size to {command, cost}", file=path,
                                field=f"{where}.fresh", value=fresh)
        for size, spec in fresh.items():
            if size not in SIZES:
                raise ManifestError(f"size must be one of {', '.join(SIZES)}", file=path,
                                    field=f"{where}.fresh", value=size)
            if (not isinstance(spec, dict) or not isinstance(spec.get("command"), str)
                    or not isinstance(spec.get("cost"), str)):
                raise ManifestError("must be {command: ..., cost: ...}", file=path,
                                    field=f"{where}.fresh.{size}", value=spec)
        if status == "fresh_only" and not fresh:
            raise ManifestError("a 'fresh_only' entry needs a fresh command", file=path,
                                field=f"{where}.fresh", value=raw.get("fresh"))
        tol = raw.get("tolerance")
        if tol is not None and not isinstance(tol, str):
            raise ManifestError("must say in words what is compared within what", file=path,
                                field=f"{where}.tolerance", value=tol)
        timeout = raw.get("timeout_s", DEFAULT_TIMEOUT_S)
        if not isinstance(timeout, (int, float)) or isinstance(timeout, bool) or timeout <= 0:
            raise ManifestError("must be a positive number of seconds", file=path,
                                field=f"{where}.timeout_s", value=timeout)
        entries.append(Entry(name=name, status=status, outputs=outputs, raw=raws, render=render,
                             also_writes=also, volatile=volatile, json_rtol=rtol, mode=mode,
                             fresh=fresh, tolerance=tol,
                             requires=_str_list(raw, "requires", where, path),
                             timeout_s=float(timeout), reason=reason,
                             allow=_str_list(raw, "allow", where, path)))
    return Manifest(path=path, root=root, entries=entries)


def select(manifest: Manifest, only: Iterable[str] | None) -> list[Entry]:
    """The entries named by ``only`` (all when empty); :class:`ManifestError` for an unknown name."""
    names = [n for item in (only or []) for n in item.split(",") if n]
    if not names:
        return list(manifest.entries)
    known = set(manifest.names())
    for n in names:
        if n not in known:
            raise ManifestError(f"no such entry (known: {', '.join(manifest.names())})",
                                file=manifest.path, field="--only", value=n)
    return [e for e in manifest.entries if e.name in names]


# ------------------------------------------------------------------ snapshot and restore

class _Snapshot:
    """The committed bytes of some files (``None``: the file did not exist), put back by
    :meth:`restore` exactly, whatever the command in between did to them."""

    def __init__(self, root: Path, rels: Iterable[str]):
        self.files: dict[Path, bytes | None] = {}
        for rel in dict.fromkeys(rels):
            p = root / rel
            self.files[p] = p.read_bytes() if p.is_file() else None

    def restore(self) -> None:
        for p, data in self.files.items():
            if data is None:
                if p.is_file():
                    p.unlink()
            elif not p.is_file() or p.read_bytes() != data:
                p.parent.mkdir(parents=True, exist_ok=True)
                tmp = p.with_name(p.name + ".validate-restore")
                tmp.write_bytes(data)
                os.replace(tmp, p)


class _Terminated(BaseException):
    """SIGTERM while a render runs: unwind through the ``finally`` that restores the files."""


def _command(cmd: str, out: Path | None = None) -> list[str]:
    argv = shlex.split(cmd.replace("{out}", shlex.quote(str(out))) if out else cmd)
    if argv and argv[0] in ("python", "python3"):
        argv[0] = sys.executable
    elif argv and argv[0] == "rocklab":
        argv[:1] = [sys.executable, "-m", "rocklab.cli"]
    return argv


def _env(root: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(root)] + [p for p in
                                                      env.get("PYTHONPATH", "").split(os.pathsep) if p])
    env.setdefault("MPLBACKEND", "Agg")
    return env


def _run(argv: list[str], root: Path, timeout: float) -> subprocess.CompletedProcess:
    old = signal.getsignal(signal.SIGTERM)

    def _term(signum, frame):
        raise _Terminated()

    in_main = True
    try:
        signal.signal(signal.SIGTERM, _term)
    except ValueError:  # not the main thread: no handler, the finally still restores
        in_main = False
    try:
        return subprocess.run(argv, cwd=root, env=_env(root), capture_output=True, text=True,
                              timeout=timeout)
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, old)


def _tail(text: str, n: int = 12) -> str:
    lines = [ln for ln in (text or "").splitlines() if ln.strip()]
    return "\n".join(lines[-n:])


# ------------------------------------------------------------------ comparison

def _mask(text: str, patterns: list[str]) -> str:
    for pat in patterns:
        text = re.sub(pat, _MASK, text)
    return text


def _numbers_close(a: Any, b: Any, rtol: float) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
            return True
        return math.isclose(a, b, rel_tol=rtol, abs_tol=0.0) or a == b
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_numbers_close(a[k], b[k], rtol) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_numbers_close(x, y, rtol) for x, y in zip(a, b))
    return a == b


def _first_diff(committed: str, fresh: str, rel: str, n: int = 16) -> str:
    lines = list(difflib.unified_diff(committed.splitlines(), fresh.splitlines(),
                                      f"{rel} (committed)", f"{rel} (fresh render)", n=0,
                                      lineterm=""))
    more = f"\n... ({len(lines) - n} more diff lines)" if len(lines) > n else ""
    return "\n".join(lines[:n]) + more


def compare_output(rel: str, committed: bytes | None, fresh: bytes | None, entry: Entry) -> str | None:
    """``None`` when the fresh output reproduces the committed one, else what differs."""
    if committed is None:
        return f"{rel}: not committed"
    if fresh is None:
        return f"{rel}: the render did not write it"
    if committed == fresh:
        return None
    try:
        c, f = committed.decode("utf-8"), fresh.decode("utf-8")
    except UnicodeDecodeError:
        return f"{rel}: binary content differs ({len(committed)} vs {len(fresh)} bytes)"
    c, f = _mask(c, entry.volatile), _mask(f, entry.volatile)
    if c == f:
        return None
    if entry.json_rtol is not None and rel.endswith(".json"):
        try:
            if _numbers_close(json.loads(c), json.loads(f), entry.json_rtol):
                return None
        except ValueError:
            pass
    return _first_diff(c, f, rel)


def _embedded_missing(stdout: str, report: str, rel: str) -> str | None:
    blocks = [b.strip("\n") for b in re.split(r"\n\s*\n", stdout) if b.strip()]
    if not blocks:
        return f"the render printed nothing to find in {rel}"
    missing = [b for b in blocks if b not in report]
    if not missing:
        return None
    first = missing[0].splitlines()
    return (f"{len(missing)} of {len(blocks)} rendered block(s) not found verbatim in {rel}; "
            f"the first:\n" + "\n".join(first[:12]))


# ------------------------------------------------------------------ the checks

def render_entry(entry: Entry, root: Path) -> Outcome:
    """Re-render one ``rendered`` entry in place, compare, and restore the committed bytes."""
    t0 = time.perf_counter()
    snap = _Snapshot(root, entry.outputs + entry.also_writes)
    committed = {rel: snap.files[root / rel] for rel in entry.outputs}
    try:
        try:
            proc = _run(_command(entry.render), root, entry.timeout_s)
        except subprocess.TimeoutExpired:
            return Outcome(entry.name, "render", "ERROR",
                           f"`{entry.render}` did not finish in {entry.timeout_s:g} s",
                           time.perf_counter() - t0)
        except OSError as exc:
            return Outcome(entry.name, "render", "ERROR", f"`{entry.render}` cannot start: {exc}",
                           time.perf_counter() - t0)
        if proc.returncode != 0:
            return Outcome(entry.name, "render", "ERROR",
                           f"`{entry.render}` exited {proc.returncode}; stderr tail:\n"
                           + _tail(proc.stderr), time.perf_counter() - t0)
        fresh = {rel: ((root / rel).read_bytes() if (root / rel).is_file() else None)
                 for rel in entry.outputs}
    finally:
        snap.restore()
    problems = []
    if entry.mode == "embedded":
        rel = entry.outputs[0]
        report = (committed[rel] or b"").decode("utf-8", "replace")
        miss = _embedded_missing(_mask(proc.stdout, entry.volatile), _mask(report, entry.volatile),
                                 rel)
        if miss:
            problems.append(miss)
        for rel in entry.outputs:  # an embedded render must not rewrite the report itself
            if fresh[rel] is not None and fresh[rel] != committed[rel]:
                problems.append(compare_output(rel, committed[rel], fresh[rel], entry))
    else:
        for rel in entry.outputs:
            d = compare_output(rel, committed[rel], fresh[rel], entry)
            if d:
                problems.append(d)
    problems = [p for p in problems if p]
    state = "STALE" if problems else "ok"
    return Outcome(entry.name, "render", state, "\n".join(problems), time.perf_counter() - t0)


def _program(req: str) -> str:
    """``yade`` or ``$ROCKLAB_YADE:yade`` (the variable's value, else the default)."""
    if req.startswith("$"):
        var, _, default = req[1:].partition(":")
        return os.environ.get(var) or default
    return req


def fresh_entry(entry: Entry, root: Path, size: str) -> Outcome | None:
    """Run an entry's fresh command at ``size`` into a temporary folder (``{out}``); the command
    compares with the committed raw file within the entry's tolerance (exit 0 within, 1 not)."""
    spec = entry.fresh.get(size)
    if spec is None or entry.tolerance is None:  # no tolerance: how to recompute, by hand
        return None
    missing = [p for p in map(_program, entry.requires) if shutil.which(p) is None]
    if missing:  # in CI (``$CI`` set) a missing program is an error, as in the YADE tests
        return Outcome(entry.name, "fresh", "ERROR" if os.environ.get("CI") else "SKIP",
                       f"needs {', '.join(missing)} on PATH")
    t0 = time.perf_counter()
    snap = _Snapshot(root, entry.outputs + entry.also_writes + entry.raw_files(root))
    with tempfile.TemporaryDirectory(prefix=f"validate-{entry.name}-") as tmp:
        try:
            try:
                proc = _run(_command(spec["command"], Path(tmp) / "out"), root, entry.timeout_s)
            except subprocess.TimeoutExpired:
                return Outcome(entry.name, "fresh", "ERROR",
                               f"`{spec['command']}` did not finish in {entry.timeout_s:g} s",
                               time.perf_counter() - t0)
        finally:
            snap.restore()
    dt = time.perf_counter() - t0
    if proc.returncode == 0:
        return Outcome(entry.name, "fresh", "ok", f"within {entry.tolerance}", dt)
    if proc.returncode == 1:
        return Outcome(entry.name, "fresh", "FAIL", f"not within {entry.tolerance}:\n"
                       + _tail(proc.stdout + "\n" + proc.stderr), dt)
    return Outcome(entry.name, "fresh", "ERROR", f"`{spec['command']}` exited {proc.returncode}; "
                   "stderr tail:\n" + _tail(proc.stderr), dt)


def prose_figures(text: str, allow: Iterable[str] = ()) -> list[str]:
    """The measured-looking figures (:data:`PROSE_FIGURE`) of markdown ``text`` outside code
    (fenced blocks and backtick spans) and outside the ``allow`` strings."""
    text = re.sub(r"```.*?```", " ", text, flags=re.S)
    text = re.sub(r"`[^`\n]*`", " ", text)
    for a in allow:
        text = text.replace(a, " ")
    return [m.group(0).strip() for m in PROSE_FIGURE.finditer(text)]


def prose_entry(entry: Entry, root: Path) -> Outcome:
    """A ``prose`` entry: ok when its outputs state no measured figure (FAIL lists them)."""
    found = []
    for p in entry.outputs:
        found += [f"{p}: {f}" for f in prose_figures((root / p).read_text(), entry.allow)]
    if found:
        return Outcome(entry.name, "listed", "FAIL",
                       "figures in a prose report (render them from a raw file, or list a design "
                       "value in `allow`): " + "; ".join(found[:20]))
    return Outcome(entry.name, "listed", "PROSE", "no measured figure")


def run(manifest: Manifest, entries: list[Entry], *, size: str = "ci", render_only: bool = False,
        log: Callable[[Outcome], None] | None = None) -> list[Outcome]:
    """Check ``entries``: re-render each ``rendered`` one, list ``no_raw`` ones, and without
    ``render_only`` run the fresh command at ``size`` where there is one. Never leaves a
    committed file changed."""
    if size not in SIZES:
        raise ManifestError(f"must be one of {', '.join(SIZES)}", file=manifest.path,
                            field="--size", value=size)
    results = []

    def add(o: Outcome | None) -> None:
        if o is not None:
            results.append(o)
            if log:
                log(o)

    for e in entries:
        if e.status == "rendered":
            add(render_entry(e, manifest.root))
        elif e.status == "no_raw":
            add(Outcome(e.name, "listed", "NO RAW", e.reason or ""))
        elif e.status == "prose":
            add(prose_entry(e, manifest.root))
        else:
            spec = e.fresh.get(size) or next(iter(e.fresh.values()))
            add(Outcome(e.name, "listed", "FRESH ONLY",
                        f"`{spec['command']}` ({spec['cost']})"))
        if not render_only:
            add(fresh_entry(e, manifest.root, size))
    return results


def summary_json(manifest: Manifest, outcomes: list[Outcome], size: str, render_only: bool) -> dict:
    """The ``--json`` summary: every outcome, the counts per state, and the commit checked."""
    try:
        commit = subprocess.run(["git", "-C", str(manifest.root), "rev-parse", "HEAD"],
                                capture_output=True, text=True, timeout=30).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        commit = None
    counts: dict[str, int] = {}
    for o in outcomes:
        counts[o.state] = counts.get(o.state, 0) + 1
    return {"schema": "rocklab.validate.all/1", "manifest": str(manifest.path), "commit": commit,
            "size": size, "render_only": render_only, "counts": counts,
            "passed": not any(o.bad for o in outcomes),
            "outcomes": [dataclasses.asdict(o) for o in outcomes]}
