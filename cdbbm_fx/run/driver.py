# SPDX-License-Identifier: MIT
"""One run driver for both methods: output, signals, checkpoints, guards, ledger, status.

:func:`run_model` runs a model's :class:`SteppingBase` (the CDBBM's static solve or DDA
steps, its quasi-static or dynamic crack growth, the FE reference's path following) and
owns everything around the steps, the same way for both methods:

* the output folder (checked before anything runs) and ``summary.json``, written
  atomically at the start (``status: running``) and at the end;
* ``history.csv``, a row per accepted step (:mod:`cdbbm_fx.run.schema`), streamed;
* the energy ledger (:class:`~cdbbm_fx.run.ledger.EnergyLedger`);
* the per-step guards (:class:`~cdbbm_fx.run.guards.StepGuard`);
* checkpoints every ``output.checkpoint_every`` steps and ``--resume``
  (:class:`~cdbbm_fx.run.restart.Restart`);
* SIGINT/SIGTERM as a *collective* stop after the step in progress (a second signal
  stops at once);
* the end of the loading protocol: a setup whose ``delta`` is not the controlled
  displacement (the MMB's mouth opening) ends when ``delta`` reaches ``max_delta``;
* the status (:class:`~cdbbm_fx.run.status.Status`) and the summary's common head and
  tail; progress lines with an ETA on rank 0.
"""

from __future__ import annotations

import signal
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from cdbbm_fx.params import ParameterError
from cdbbm_fx.run.folder_lock import folder_lock
from cdbbm_fx.run.guards import StepGuard
from cdbbm_fx.run.history import HistoryWriter, write_json_atomic
from cdbbm_fx.run.ledger import EnergyLedger
from cdbbm_fx.run.restart import Restart
from cdbbm_fx.run.status import RunFailure, Status

__all__ = ["DELTA_END_TOLERANCE", "Record", "RunResult", "SteppingBase", "check_out_dir",
           "run_model"]

#: A run whose ``delta`` is not the controlled displacement ends once
#: ``delta ≥ (1 − DELTA_END_TOLERANCE)·max_delta`` (the penalty supports of the CDBBM
#: move by ~1e-7 of it).
DELTA_END_TOLERANCE = 1e-5


@dataclass
class RunResult:
    """What a run produced (the same on every rank, for both methods).

    Attributes:
        summary: The ``summary.json`` content.
        history: One dict per accepted step (the ``history.csv`` rows).
        deflection: Mid-line ``(x, v)`` rows [mm] of a setup with a profile, or None.
        unknowns: Final local DOF array (this rank), or None.
    """

    summary: dict[str, Any]
    history: list[dict[str, float]] = field(default_factory=list)
    deflection: npt.NDArray[np.float64] | None = None
    unknowns: npt.NDArray[np.float64] | None = None


class Record(NamedTuple):
    """One accepted step as the stepping measured it.

    Attributes:
        row: The history row without ``external_work`` and ``energy_residual`` (the
            ledger's), unless the stepper integrates the work itself (``work``).
        controlled: The controlled displacement V [mm] and the force P [N], or None.
        work: W [N·mm] integrated by the stepper, or None.
        unknowns: This rank's unknowns after the step (fields, final state), or None.
    """

    row: dict[str, float]
    controlled: tuple[float, float] | None = None
    work: float | None = None
    unknowns: npt.NDArray[np.float64] | None = None


class SteppingBase:
    """How one model steps, measures and summarises a run (one per run).

    Subclasses set :attr:`columns` and :attr:`num_steps`, implement :meth:`execute`
    and :meth:`record`, and return their checkpoint parts from :meth:`parts`.
    """

    columns: tuple[str, ...] = ()
    #: Nominal number of steps (progress lines; 1 for a single solve).
    num_steps: int = 1

    def __init__(self, guard: StepGuard) -> None:
        self.guard = guard
        #: set by a resume: called once the stepper exists, before the first step
        self.restore: Callable[[], None] | None = None

    def start(self) -> None:
        """Hand a resumed run its checkpointed state (call once the stepper exists)."""
        if self.restore is not None:
            self.restore()

    def execute(self, on_step: Callable[[Any], None]) -> None:
        """Run the steps, calling ``on_step(state)`` after each accepted one."""
        raise NotImplementedError

    def record(self, state: Any) -> Record:
        """The history row and measures of an accepted step (collective)."""
        raise NotImplementedError

    def parts(self) -> dict[str, Any]:
        """The stateful parts of a checkpoint (``{}``: this run cannot be resumed)."""
        return {}

    def finish(self, summary: dict[str, Any], result: RunResult,
               out_dir: Path | None) -> None:
        """Add the method's results to the summary (collective)."""


class _Interrupted(Exception):
    pass


class _ProtocolEnd(Exception):
    pass


def check_out_dir(out_dir: Path) -> None:
    """Refuse an output folder that cannot be one (before anything runs)."""
    if out_dir.exists() and not out_dir.is_dir():
        raise ParameterError(f"--out {out_dir}: is an existing file, not a folder; name a "
                             "folder (it is created)")
    for parent in out_dir.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ParameterError(f"--out {out_dir}: {parent} is a file, not a folder")
            break


def _progress(step: int, num_steps: int, row: dict[str, float], elapsed: float,
              done_steps: int, fraction: float | None) -> str:
    line = (f"  step {step}" + (f"/{num_steps}" if num_steps > 1 else "")
            + f" t={row['time']:.4g} ms delta={row['delta']:.6g} mm load={row['load']:.5g} N")
    if fraction is not None and 0.0 < fraction < 1.0:
        line += f"  ETA {elapsed * (1.0 - fraction) / fraction:.1f} s"
    elif num_steps > 1 and done_steps:
        line += f"  ETA {elapsed / done_steps * max(0, num_steps - step):.1f} s"
    return line


def run_model(
    model: Any,
    stepping: SteppingBase,
    out_dir: Path | str | None,
    *,
    progress: bool = False,
    resume: bool = False,
    observer: Callable[[dict[str, float], Record], None] | None = None,
) -> RunResult:
    """Run ``stepping`` of ``model`` (module docstring); the same on every rank.

    The model provides ``scene``, ``comm``, ``method`` (``"cdbbm"`` or ``"fem"``),
    ``summary_head()``, ``timings()`` and ``field_writer(out_dir)`` (None without
    ``output.fields``).

    Args:
        model: The model.
        stepping: Its stepping of this run.
        out_dir: Output folder (created), or None to write nothing.
        progress: Print a line per step on rank 0.
        resume: Continue the checkpointed run in ``out_dir``.
        observer: Called on every rank after every accepted step, once its row is
            checked and written, as ``observer(row, record)`` (the history row and the
            stepping's :class:`Record`, with this rank's unknowns): frames of an
            animation, a live plot. It must not change the model.

    Returns:
        The summary, history and measured lines. A run that fails (a step that does not
        converge, a failed check) returns with ``status: failed``; an unexpected error
        is raised after the summary (``status: error``) is written.
    """
    out = Path(out_dir) if out_dir is not None else None
    if out is not None:
        check_out_dir(out)
    with folder_lock(out, model.comm):
        return _run_locked(model, stepping, out, progress, resume, observer)


def _run_locked(model: Any, stepping: SteppingBase, out: Path | None, progress: bool,
                resume: bool,
                observer: Callable[[dict[str, float], Record], None] | None) -> RunResult:
    """:func:`run_model` while this run holds its folder."""
    scene, comm = model.scene, model.comm
    rank0 = comm.rank == 0
    t_start = time.perf_counter()
    ledger = EnergyLedger()
    restart = Restart(comm, scene, model.method, stepping, ledger, out, resume)
    writer = HistoryWriter(out / "history.csv" if (out is not None and rank0) else None,
                           stepping.columns)
    summary = model.summary_head()
    summary["status"] = Status.RUNNING.value
    result = RunResult(summary)
    restart.begin(result, writer)
    if out is not None and rank0:
        write_json_atomic(out / "summary.json", summary)
    comm.Barrier()  # the folder exists before any rank opens a file in it
    fields = model.field_writer(out) if out is not None else None
    setup = scene.setup
    control = setup.control
    ends_on_delta = control is not None and not setup.delta_is_controlled
    every = scene.output.every

    def on_step(state: Any) -> None:
        rec = stepping.record(state)
        row = rec.row
        if rec.controlled is not None and rec.work is None:
            ledger.add_step(*rec.controlled)
        ledger.balance(row, rec.work)
        row = {c: row[c] for c in stepping.columns}
        stepping.guard.check(int(row["step"]), float(row["time"]), row)
        result.history.append(row)
        if rec.unknowns is not None:
            result.unknowns = rec.unknowns
        if int(row["step"]) % every == 0:
            writer.append(row)
            if fields is not None:
                fields.write(rec.unknowns, row["time"])
        restart.on_step(int(row["step"]), result)
        if observer is not None:
            observer(row, rec)
        if progress and rank0 and stepping.num_steps > 1:
            fraction = (row["delta"] / control.max_delta if control is not None else None)
            print(_progress(int(row["step"]), stepping.num_steps, row,
                            time.perf_counter() - t_start,
                            int(row["step"]) - restart.step, fraction), flush=True)
        if comm.allreduce(stop["requested"], op=_max_op()):  # collective: all stop
            raise _Interrupted()
        if ends_on_delta and row["delta"] >= (1.0 - DELTA_END_TOLERANCE) * control.max_delta:
            raise _ProtocolEnd()

    status, detail = Status.COMPLETED, "the loading protocol ran to its end"
    # SIGINT/SIGTERM only request a stop, taken after the current step is on disk: an
    # exception raised at an arbitrary point can be swallowed (in a destructor, or by a
    # library turning it into its own error); a second signal stops at once. Both are
    # handled explicitly: a run started in the background inherits SIGINT ignored.
    stop = {"requested": 0}

    def request_stop(signum: int, frame: Any) -> None:
        if stop["requested"]:
            raise _Interrupted()
        stop["requested"] = 1

    previous = {sig: signal.signal(sig, request_stop) for sig in (signal.SIGINT,
                                                                  signal.SIGTERM)}
    error: BaseException | None = None
    try:
        stepping.execute(on_step)
        if ends_on_delta:  # the stepping ran out of steps before delta reached its end
            assert control is not None
            last = result.history[-1]["delta"] if result.history else 0.0
            raise RunFailure(f"delta = {last:.6g} mm did not reach loading.max_delta = "
                             f"{control.max_delta:g} mm within the steps allowed",
                             step=len(result.history), check="protocol")
    except _ProtocolEnd:
        detail = f"delta reached loading.max_delta = {control.max_delta:g} mm"  # type: ignore[union-attr]
    except (KeyboardInterrupt, _Interrupted):
        status, detail = Status.INTERRUPTED, f"interrupted after {len(result.history)} steps"
    except RunFailure as err:
        status, detail = Status.FAILED, str(err)
        summary["failure"] = {"step": err.step, "check": err.check, "message": str(err)}
    except Exception as err:
        status, detail, error = Status.ERROR, f"{type(err).__name__}: {err}", err
        summary["error"] = detail
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if result.history and int(result.history[-1]["step"]) % every != 0:
            writer.append(result.history[-1])  # always keep the last accepted step
        writer.close()
        if fields is not None:
            fields.close()
    _finish(model, stepping, ledger, summary, result, status, detail, out, t_start)
    if error is not None:
        raise error
    return result


def _finish(model: Any, stepping: SteppingBase, ledger: EnergyLedger,
            summary: dict[str, Any], result: RunResult, status: Status, detail: str,
            out: Path | None, t_start: float) -> None:
    """The summary's common tail, the method's part, and the atomic write (collective)."""
    hist = result.history
    summary["status"] = status.value
    summary["status_detail"] = detail
    summary["steps"] = len(hist)
    peak = max(hist, key=lambda r: abs(r["load"]), default=None)
    summary["peak_load"] = abs(peak["load"]) if peak is not None else 0.0
    summary["delta_at_peak"] = peak["delta"] if peak is not None else 0.0
    summary["step_at_peak"] = int(peak["step"]) if peak is not None else 0
    if hist:
        summary["final"] = dict(hist[-1])
        summary["final_delta"] = hist[-1]["delta"]
        summary["max_energy_residual"] = ledger.max_residual
    stepping.finish(summary, result, out)
    timings = model.timings()
    summary["wall_time_s"] = time.perf_counter() - t_start + sum(
        v for k, v in timings.items() if k.startswith("setup:"))
    summary["timings_s"] = timings
    if out is not None and model.comm.rank == 0:
        write_json_atomic(out / "summary.json", summary)
    model.comm.Barrier()  # every rank returns after the files are complete


def _max_op() -> Any:
    from mpi4py import MPI

    return MPI.MAX

