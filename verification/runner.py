# SPDX-License-Identifier: MIT
"""Independent, resumable ``cdbbm run`` processes for the fracture studies (DCB, ENF, MMB).

A :class:`RunSpec` names one run: case, method (``cdbbm`` or ``fem``) and overrides. Its
output folder is derived from those three, so the same run requested by two sections (a
sweep's middle variant and a cost-sweep level, say) runs once. :func:`run_all` starts the
runs as separate processes, ``workers`` at a time (two on a 2-core machine), prints one
line per finished run with an ETA, and skips a run whose ``summary.json`` already says
``completed`` and was made by the same solver code (a hash of ``cdbbm_fx`` and
``reference_fem``, :func:`code_fingerprint`): stopping the report and starting it again
fills in only what is missing, and a code change reruns everything.
One failing run loses nothing else; its status and stderr tail are kept.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "RunOutput",
    "RunSpec",
    "case_defaults",
    "code_fingerprint",
    "load_run",
    "run_all",
]

@cache
def _defaults(case: str) -> dict[str, Any]:
    from cdbbm_fx.scene import create_scene

    return create_scene(case).parameters()


def case_defaults(case: str) -> dict[str, Any]:
    """The default parameters of a built-in case (a copy; ``{}`` for an unknown case)."""
    from cdbbm_fx.params import ParameterError

    try:
        return dict(_defaults(case))
    except ParameterError:
        return {}


#: Seconds one run may take before it is stopped (a stuck run must not hold the report).
TIMEOUT_S = 3600.0

class _LiveRuns:
    """The run processes of one :func:`run_all`, stopped together when it is interrupted.

    Starting a process and stopping them all are serialised by one lock, and a stopped set
    starts no more: a worker thread that is between its reuse check and its ``Popen`` when
    the interrupt arrives would otherwise start a run nobody stops, which then writes its
    folder alongside the next study that resumes it.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._procs: set[subprocess.Popen[bytes]] = set()
        self._stopped = False

    def start(self, command: list[str], stderr: Any) -> subprocess.Popen[bytes] | None:
        """The started process, or None once the set is stopped."""
        with self._lock:
            if self._stopped:
                return None
            proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=stderr)
            self._procs.add(proc)
            return proc

    def discard(self, proc: subprocess.Popen[bytes]) -> None:
        with self._lock:
            self._procs.discard(proc)

    def stop(self) -> None:
        """Kill the runs in progress and wait for them; start no more."""
        with self._lock:
            self._stopped = True
            procs = list(self._procs)
        for proc in procs:
            proc.kill()
        for proc in procs:
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:  # unkillable (D state): nothing more to do
                pass


def _terminate(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)


@dataclass(frozen=True)
class RunSpec:
    """One run: ``cdbbm run CASE --method METHOD --set KEY=VALUE...``.

    Attributes:
        case: Built-in case name.
        method: ``"cdbbm"`` or ``"fem"``.
        overrides: Dotted parameter overrides (units of the parameter table).
        label: Human-readable name for progress lines and tables.
    """

    case: str
    method: str = "cdbbm"
    overrides: tuple[tuple[str, Any], ...] = ()
    label: str = ""

    @classmethod
    def of(cls, case: str, method: str = "cdbbm", overrides: dict[str, Any] | None = None,
           label: str = "") -> RunSpec:
        """Build a spec from a dict of overrides (order does not matter).

        Overrides equal to the case's defaults are dropped, so that equal runs share one
        key (and one folder) however they were requested.
        """
        from cdbbm_fx.plugins import method_names

        if method not in method_names():
            raise ValueError(f"method must be one of {', '.join(method_names())}, "
                             f"got {method!r}")
        defaults = case_defaults(case)
        items = tuple(sorted((k, v) for k, v in (overrides or {}).items()
                             if not (k in defaults and defaults[k] == v)))
        return cls(case, method, items, label or ", ".join(f"{k}={v}" for k, v in items))

    @property
    def key(self) -> str:
        """Folder name: case, method and a short hash of the overrides.

        A scene file counts by its name and its content (and that of a mesh file it
        names, through the resolved parameters).
        """
        parts: list[Any] = [self.case, self.method, list(self.overrides)]
        name = self.case
        if self.case.endswith(".toml"):
            path = Path(self.case)
            name = path.stem
            parts.append(hashlib.sha1(path.read_bytes()).hexdigest() if path.is_file()
                         else "missing")
        text = json.dumps(parts, default=str)
        digest = hashlib.sha1(text.encode()).hexdigest()[:10]
        return f"{name}-{self.method}-{digest}"

    def command(self, out: Path) -> list[str]:
        """The ``cdbbm run`` command line writing into ``out``."""
        cmd = [sys.executable, "-m", "cdbbm_fx.cli", "run", self.case, "--method",
               self.method, "--out", str(out), "--quiet"]
        for key, value in self.overrides:
            text = str(value).lower() if isinstance(value, bool) else str(value)  # TOML
            cmd += ["--set", f"{key}={text}"]
        return cmd


@dataclass
class RunOutput:
    """What a finished (or failed) run left behind.

    Attributes:
        spec: The run.
        folder: Its output folder.
        status: ``summary.json``'s status, or ``"failed: ..."`` / ``"missing output"``.
        summary: The parsed ``summary.json`` (empty when missing).
        history: Columns of ``history.csv`` as arrays (empty when missing).
        reused: True when a completed earlier run was reused.
        process: Return code, stderr tail, process wall time and the child's CPU time
            (user + system) [s] of this invocation; the CPU time is what the run would
            take on an idle core, whatever else the machine was doing.
    """

    spec: RunSpec
    folder: Path
    status: str
    summary: dict[str, Any] = field(default_factory=dict)
    history: dict[str, np.ndarray] = field(default_factory=dict)
    reused: bool = False
    process: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True when the run completed and left a history."""
        return self.status == "completed" and "delta" in self.history

    @property
    def wall_time_s(self) -> float | None:
        """The run's own wall time [s] (from its summary: excludes process start-up)."""
        w = self.summary.get("wall_time_s")
        return None if w is None else float(w)


def load_run(spec: RunSpec, folder: Path) -> RunOutput:
    """Read ``summary.json`` and ``history.csv`` of ``folder`` (no run)."""
    try:
        summary = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError) as err:
        return RunOutput(spec, folder, f"missing output: {err}")
    history: dict[str, np.ndarray] = {}
    try:
        with open(folder / "history.csv", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
        if rows:
            for name in rows[0]:
                try:
                    history[name] = np.array([float(r[name]) for r in rows])
                except (TypeError, ValueError):
                    continue
    except OSError:
        pass
    return RunOutput(spec, folder, str(summary.get("status", "unknown")), summary, history)


@cache
def code_fingerprint() -> str:
    """A hash of the solvers' sources (cdbbm_fx, reference_fem).

    A completed run made by other code is not reused.
    """
    import cdbbm_fx

    digest = hashlib.sha1()
    roots = [Path(cdbbm_fx.__file__).parent]
    try:
        import reference_fem

        roots.append(Path(reference_fem.__file__).parent)
    except ModuleNotFoundError:
        pass
    for root in roots:
        for path in sorted(root.rglob("*.py")):
            digest.update(path.relative_to(root.parent).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _reusable(folder: Path) -> dict[str, Any] | None:
    """The process record of a completed run made by the current code, else None."""
    try:
        if json.loads((folder / "summary.json").read_text()).get("status") != "completed":
            return None
        info = json.loads((folder / "process.json").read_text())
    except (OSError, ValueError):
        return None
    return info if info.get("code") == code_fingerprint() else None


def _completed(folder: Path) -> bool:
    return _reusable(folder) is not None


def _execute(spec: RunSpec, folder: Path, live: _LiveRuns) -> RunOutput:
    info_done = _reusable(folder)
    if info_done is not None:
        done = load_run(spec, folder)
        done.reused = True
        done.process = info_done  # what the run that made it measured
        return done
    t0 = time.perf_counter()
    folder.mkdir(parents=True, exist_ok=True)
    log = folder / "stderr.txt"
    timed_out = threading.Event()
    with open(log, "w", encoding="utf-8") as err:
        proc = live.start(spec.command(folder), err)
        if proc is None:
            raise KeyboardInterrupt  # the study is being stopped
        running = proc

        def time_out() -> None:  # a stuck run must not hold the report
            timed_out.set()
            running.kill()

        timer = threading.Timer(TIMEOUT_S, time_out)
        timer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)  # the child's own CPU time
        finally:
            timer.cancel()
            live.discard(proc)
        proc.returncode = os.waitstatus_to_exitcode(status)
    info: dict[str, Any] = {
        "returncode": proc.returncode,
        "stderr": log.read_text(encoding="utf-8", errors="replace")[-2000:],
        "cpu_time_s": usage.ru_utime + usage.ru_stime,
        "code": code_fingerprint(),
    }
    if timed_out.is_set():
        info["stderr"] += f"\nstopped after {TIMEOUT_S:g} s"
    info["process_time_s"] = time.perf_counter() - t0
    (folder / "process.json").write_text(json.dumps(info), encoding="utf-8")
    out = load_run(spec, folder)
    out.process = info
    if out.status.startswith("missing") and info["returncode"] != 0:
        last = (info["stderr"].strip().splitlines() or ["no message"])[-1]
        out.status = f"failed: {last[:300]}"
    return out


def run_all(
    specs: Sequence[RunSpec],
    root: Path,
    *,
    workers: int = 2,
    progress: Callable[[str], None] = print,
    estimate_s: Callable[[RunSpec], float] | None = None,
) -> dict[str, RunOutput]:
    """Run every distinct spec (``workers`` processes at a time) and read its outputs.

    Args:
        specs: The runs; duplicates (same case, method and overrides) run once.
        root: Parent folder of the runs' folders.
        workers: Processes at a time.
        progress: Where the per-run lines go.
        estimate_s: Expected wall time of a run [s] for the first ETA (later ETAs scale
            it by the measured/estimated ratio of the finished runs); None: average so far.

    Returns:
        ``{spec.key: RunOutput}`` in the order of ``specs``.
    """
    root.mkdir(parents=True, exist_ok=True)
    first: dict[str, RunSpec] = {}
    for s in specs:
        first.setdefault(s.key, s)  # the first request names the run
    unique = list(first.values())
    est = {s.key: 0.0 if _completed(root / s.key) else (estimate_s(s) if estimate_s else 1.0)
           for s in unique}  # a run to be reused costs nothing
    results: dict[str, RunOutput] = {}
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if main else None
    live = _LiveRuns()
    try:
        _pool(unique, root, workers, est, results, progress, live)
    except BaseException:  # interrupted: stop the runs in progress (completed ones stay)
        live.stop()
        raise
    finally:
        if main:
            signal.signal(signal.SIGTERM, previous)
    return {s.key: results[s.key] for s in specs}


def _pool(unique: list[RunSpec], root: Path, workers: int, est: dict[str, float],
          results: dict[str, RunOutput], progress: Callable[[str], None],
          live: _LiveRuns) -> None:
    t0 = time.perf_counter()
    spent = {"measured": 0.0, "estimated": 0.0}
    pool = ThreadPoolExecutor(max_workers=max(1, workers))
    try:
        futures = {pool.submit(_execute, s, root / s.key, live): s for s in unique}
        for i, fut in enumerate(as_completed(futures), 1):
            spec = futures[fut]
            out = fut.result()
            results[spec.key] = out
            if not out.reused:
                spent["measured"] += out.process["process_time_s"]
                spent["estimated"] += est[spec.key]
            left = sum(est[s.key] for s in unique if s.key not in results)
            ratio = spent["measured"] / spent["estimated"] if spent["estimated"] else 1.0
            eta = left * ratio / max(1, workers)
            took = ("reused" if out.reused else
                    f"{out.process['process_time_s']:6.1f} s "
                    f"(CPU {out.process['cpu_time_s']:5.1f} s)")
            elapsed = time.perf_counter() - t0
            progress(f"  [{i:>3}/{len(unique)}] {spec.case:<4} {spec.method:<5} "
                     f"{spec.label[:48]:<48} {out.status[:24]:<10} {took}  "
                     f"elapsed {elapsed:5.0f} s, ETA {eta:5.0f} s")
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
