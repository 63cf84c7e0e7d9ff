# SPDX-License-Identifier: MIT
"""The CDBBM model of a scene: its sub-blocks, terms and stepping (DESIGN.md §1).

Pipeline: scene → specimen setup → mesh and tags (:mod:`~cdbbm_fx.subblocks.meshing`) → sub-block
context (:mod:`~cdbbm_fx.subblocks.context`) → only the terms the scene calls for
(:mod:`~cdbbm_fx.terms.create`) → system (:mod:`~cdbbm_fx.solve.system`) → a stepping, run by the
shared run driver (:mod:`cdbbm_fx.run`):

* a scene with cohesive springs: quasi-static crack growth
  (:mod:`~cdbbm_fx.stepping.quasi_static`), or with inertia the DDA step with crack growth
  (:mod:`~cdbbm_fx.stepping.dynamic`);
* bodies in contact (the blocks): DDA steps with the open–close iteration
  (:mod:`~cdbbm_fx.stepping.contact`);
* otherwise one static solve, or DDA steps with inertia (:mod:`~cdbbm_fx.stepping.linear`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from cdbbm_fx._compat import import_dolfinx, versions
from cdbbm_fx._threads import limit_blas_threads
from cdbbm_fx.output.measures import Measures, region_centre
from cdbbm_fx.output.post import PointDisplacement
from cdbbm_fx.run import Record, RunFailure, RunResult, SteppingBase, run_model
from cdbbm_fx.run.guards import ENERGY_GAIN_TOLERANCE, StepGuard
from cdbbm_fx.run.history import write_csv
from cdbbm_fx.run.schema import CONTACT, CORE, DYNAMIC, FRACTURE, SOLVER, columns
from cdbbm_fx.scene import Scene, SceneError
from cdbbm_fx.solve.system import SingularSystemError, SubBlockSystem, TermTimer
from cdbbm_fx.stepping.dynamic import DynamicCrackState, DynamicCrackStepper
from cdbbm_fx.stepping.linear import DDAStepper, StepState, solve_static
from cdbbm_fx.stepping.quasi_static import CrackStepState, QuasiStaticCrackStepper, StepFailure
from cdbbm_fx.subblocks.context import SubBlockContext, create_context
from cdbbm_fx.subblocks.meshing import create_mesh
from cdbbm_fx.terms import Operator
from cdbbm_fx.terms.create import create_terms
from cdbbm_fx.validation import check_cdbbm_scene

__all__ = ["MAX_DELTA_OVERRUN", "STATEFUL_TERMS", "CDBBMModel", "RunResult"]

#: Terms that carry state from step to step. One of these without ``state_dict`` makes a
#: run non-resumable (no checkpoint, said in the summary) instead of resumed wrongly.
STATEFUL_TERMS = ("cohesive", "contact")

#: A run whose ``delta`` is not the controlled displacement V (the MMB's mouth opening)
#: steps V on, in the same increments, up to this multiple of ``loading.max_delta`` until
#: ``delta`` reaches it.
MAX_DELTA_OVERRUN = 4.0


class CDBBMModel:
    """A CDBBM model of a scene.

    Args:
        scene: The validated scene.
        comm: MPI communicator (default ``COMM_WORLD``).

    Example::

        import cdbbm_fx
        result = cdbbm_fx.CDBBMModel(cdbbm_fx.create_scene("cantilever")).run("out")
    """

    method = "cdbbm"
    #: Parameters this method does not take (``cdbbm compare`` says so).
    ignores = ("fem.*",)

    def __init__(self, scene: Scene, comm: Any = None) -> None:
        check_cdbbm_scene(scene)  # method-specific checks, before any mesh is built
        import_dolfinx()
        limit_blas_threads()
        from mpi4py import MPI

        self.scene = scene
        self.comm = MPI.COMM_WORLD if comm is None else comm
        self.timer = TermTimer()
        t0 = time.perf_counter()
        self.mesh_data = create_mesh(scene, self.comm)
        self.ctx: SubBlockContext = create_context(scene, self.mesh_data)
        self.timer.add("setup:mesh", time.perf_counter() - t0)
        t0 = time.perf_counter()
        self.parts = create_terms(self.ctx)
        self.terms = self.parts.terms
        self.cohesive, self.contact = self.parts.cohesive, self.parts.contact
        if self.cohesive is None and self.ctx.setup.control is not None:
            raise SceneError(f"case {scene.case}: effects.cohesive = false is not supported "
                             "by the fracture solver yet")
        self.measures = Measures(self.ctx, self.parts)
        self.timer.add("setup:terms", time.perf_counter() - t0)
        self.system = SubBlockSystem(self.ctx, self.terms, self.timer)
        if not scene.effects.inertia and self.cohesive is None:
            self._check_supports()

    def _check_supports(self) -> None:
        """A static scene whose body (block) nothing holds fails here, before any solve.

        :func:`cdbbm_fx.solve.supports.find_free_bodies` with the contacts closed at the
        start; raises :class:`~cdbbm_fx.scene.SceneError` naming the block and the fix.
        """
        from cdbbm_fx.solve.supports import describe_free_bodies, find_free_bodies

        blocks = self.ctx.setup.blocks
        body = np.zeros(self.ctx.topology.num_local, np.int64)
        if blocks is not None:  # the rectangle holding each sub-block's centroid
            c = self.ctx.topology.centroids
            inside = ((c[:, None, 0] > blocks[None, :, 0]) & (c[:, None, 0] < blocks[None, :, 2])
                      & (c[:, None, 1] > blocks[None, :, 1]) & (c[:, None, 1] < blocks[None, :, 3]))
            body = np.argmax(inside, axis=1).astype(np.int64)
        contact = self.contact
        if contact is not None:  # the contacts of the start, as the static solve sees them
            counters = (contact.detections, contact.pattern_rebuilds)
            contact.begin_step(np.zeros(self.ctx.num_local_dofs))
            contact.detections, contact.pattern_rebuilds = counters
            contact.needs_new_pattern = False  # the run's matrices are made later
        K = self.system.assemble(self.system.create_matrix(), Operator.STIFFNESS)
        try:
            free = find_free_bodies(self.system, K, body, contact)
        finally:
            K.destroy()
        if free:
            raise SceneError(describe_free_bodies(free, blocks,
                                                  boundary_contact=self.scene.contact.boundary))

    def run(
        self, out_dir: Path | str | None = None, *, progress: bool = False,
        resume: bool = False,
        observer: Callable[[dict[str, float], Record], None] | None = None,
    ) -> RunResult:
        """Run the scene through the run driver (:func:`cdbbm_fx.run.run_model`).

        Writes ``history.csv`` (a row per accepted step, streamed), ``summary.json`` and,
        for a setup with a profile, ``deflection.csv``. SIGINT/SIGTERM stop the run with
        ``status: "interrupted"`` and every completed step on disk; stepped runs write a
        checkpoint every ``output.checkpoint_every`` steps.

        Args:
            out_dir: Output folder (created); None writes nothing.
            progress: Print a line per step with an ETA on rank 0 (stepped runs).
            resume: Continue the checkpointed run in ``out_dir`` (same scene, same number
                of ranks): its history up to the checkpoint is kept, later rows are redone.
            observer: Called after every accepted step as ``observer(row, record)``
                (:func:`cdbbm_fx.run.run_model`), e.g. to draw frames of an animation.

        Returns:
            The run's summary, history and deflection line.
        """
        stepping: SteppingBase
        if self.cohesive is not None:
            stepping = (_DynamicCrackStepping(self) if self.scene.effects.inertia
                        else _CrackStepping(self))
        elif self.contact is not None:
            stepping = _ContactStepping(self)
        else:
            stepping = _LinearStepping(self)
        return run_model(self, stepping, out_dir, progress=progress, resume=resume,
                         observer=observer)

    # -- what the run driver asks of a model ----------------------------------------------
    def summary_head(self) -> dict[str, Any]:
        """The summary's head: the run's scene, method, size and terms."""
        num_cells = self.ctx.msh.topology.index_map(2).size_global
        return {
            "case": self.scene.case,
            "method": self.method,
            "source": self.scene.source,
            "parameters": self.scene.parameters(),
            "setup": self.ctx.setup.describe(),
            "mpi_ranks": self.comm.size,
            "cells": num_cells,
            "sub_blocks": num_cells,
            "unknowns": num_cells * 6,
            "cell_type": self.ctx.msh.topology.cell_name(),
            "versions": versions(),
            "terms": {t.name: t.describe() for t in self.terms},
        }

    def timings(self) -> dict[str, float]:
        """Seconds per phase and term, the maximum over ranks."""
        return self.timer.max_over_ranks(self.comm)

    def field_writer(self, out_dir: Path) -> Any:
        """The ``fields.xdmf`` writer where ``output.fields`` asks for it, else None."""
        if not self.scene.output.fields:
            return None
        from cdbbm_fx.output.fields import FieldWriter

        return FieldWriter(self.ctx, out_dir / "fields.xdmf", cohesive=self.cohesive)

    def stiffness_energy(self, unknowns: npt.NDArray[np.float64], time: float) -> float:
        """Energy stored in every stiffness term [N·mm] (collective)."""
        return self.system.stored_energy(unknowns, time)


def _failed_check(err: StepFailure) -> str:
    """The check a step failure fails: ``singular system`` (null pivots) or ``convergence``."""
    return "singular system" if isinstance(err, SingularSystemError) else "convergence"


class _CDBBMStepping(SteppingBase):
    """What every CDBBM stepping shares: the guard, the checkpoint parts, the summary."""

    def __init__(self, model: CDBBMModel) -> None:
        super().__init__(StepGuard(model.cohesive, model.comm,
                                   energy=model.cohesive is not None,
                                   dynamic=model.scene.effects.inertia))
        self.model = model
        self.stepper: Any = None

    def _run_stepper(self, on_step: Callable[[Any], None]) -> None:
        """Run the stepper; a step that does not converge is the run's failure."""
        accepted = {"steps": 0}

        def counted(state: Any) -> None:
            on_step(state)
            accepted["steps"] = state.step

        try:
            self.stepper.run(counted)
        except StepFailure as err:
            raise RunFailure(str(err), step=accepted["steps"] + 1,
                             check=_failed_check(err)) from err

    def parts(self) -> dict[str, Any]:
        """The stepper and every term with state (``{}`` for a run of one solve)."""
        if self.stepper is None:
            return {}
        terms = {t.name: t for t in self.model.terms
                 if hasattr(t, "state_dict") or t.name in STATEFUL_TERMS}
        return {"stepper": self.stepper, **terms}

    def finish(self, summary: dict[str, Any], result: RunResult,
               out_dir: Path | None) -> None:
        """The strain energy of every stiffness term at the end."""
        m, hist = self.model, result.history
        if result.unknowns is not None and hist:
            t_last = hist[-1]["time"]
            summary["strain_energy_by_term"] = {
                t.name: m.comm.allreduce(t.energy(result.unknowns, t_last))
                for t in m.terms if t.operator is Operator.STIFFNESS
            }


class _LinearStepping(_CDBBMStepping):
    """A linear scene (the cantilever): a static solve, or DDA steps with inertia."""

    columns = CORE

    def execute(self, on_step: Callable[[Any], None]) -> None:
        m = self.model
        s = m.scene.solver
        if m.scene.effects.inertia:
            self.stepper = DDAStepper(
                m.system, dt=s.dt, t_end=s.t_end, dynamic_ratio=s.dynamic_ratio,
                prefix=s.petsc_prefix, lu_package=s.lu_package, timer=m.timer,
            )
            self.num_steps = self.stepper.num_steps
            self.start()
            self._run_stepper(on_step)
        else:
            try:
                state = solve_static(m.system, prefix=s.petsc_prefix, lu_package=s.lu_package,
                                     timer=m.timer)
            except StepFailure as err:
                raise RunFailure(str(err), step=1, check=_failed_check(err)) from err
            on_step(state)

    def record(self, state: StepState) -> Record:
        m = self.model
        row = {
            "step": state.step,
            "time": state.time,
            "delta": m.measures.delta(state.unknowns),
            "load": m.measures.load(state.unknowns, state.time),
            "elastic_energy": state.elastic_energy,
            "kinetic_energy": state.kinetic_energy,
            "dissipated_energy": 0.0,
        }
        return Record(row, work=state.external_work, unknowns=state.unknowns)

    def finish(self, summary: dict[str, Any], result: RunResult,
               out_dir: Path | None) -> None:
        """Tip deflection, the profile's line (``deflection.csv``), an exact reference."""
        super().finish(summary, result, out_dir)
        m = self.model
        setup = m.ctx.setup
        if result.history and setup.delta_region is not None:
            summary["tip_deflection"] = result.history[-1]["delta"]
        if result.unknowns is not None and setup.profile is not None:
            p = setup.profile
            root, tip = region_centre(m.ctx, p.start), region_centre(m.ctx, p.end)
            xs = np.linspace(0.0, 1.0, p.points)[:, None] * (tip - root)[None, :] + root[None, :]
            line = PointDisplacement(m.ctx, xs).compute(result.unknowns)
            result.deflection = np.column_stack([xs[:, 0], line[:, p.component]])
            if out_dir is not None and m.comm.rank == 0:
                write_csv(out_dir / "deflection.csv", ("x", "v"), result.deflection.tolist())
        summary.update(m.scene.specimen.reference(m.scene, summary))


class _CrackStepping(_CDBBMStepping):
    """Cohesive crack growth under displacement control, quasi-static."""

    def __init__(self, model: CDBBMModel) -> None:
        super().__init__(model)
        control = model.ctx.setup.control
        assert control is not None
        self.control = control
        t_end = control.max_delta / control.rate
        increments = control.steps
        if not model.ctx.setup.delta_is_controlled:  # the run ends on delta (driver)
            increments = round(MAX_DELTA_OVERRUN * control.steps)
        self.times = t_end / control.steps * np.arange(1, increments + 1)
        self.num_steps = control.steps
        extra = () if model.contact is None else CONTACT
        dynamic = DYNAMIC if model.scene.effects.inertia else ()
        self.columns = columns(CORE, FRACTURE, SOLVER, tuple(model.measures.columns),
                               dynamic, extra, ("damaged_springs",))
        crack = model.ctx.setup.crack
        self.a0 = crack.precrack_end if crack is not None else model.scene.geometry.a0
        #: The committed sub-steps of the traced snap-backs (quasi-static runs with
        #: ``solver.snap_back = trace``): step, time [ms], delta [mm], load [N] each;
        #: written to ``snap_back.csv`` (this run's part only, after a resume).
        self.snap_back_path: list[dict[str, float]] = []
        self._last_step = 0

    def execute(self, on_step: Callable[[Any], None]) -> None:
        m, s = self.model, self.model.scene.solver
        assert m.cohesive is not None
        self.stepper = QuasiStaticCrackStepper(
            m.system, m.cohesive, times=list(self.times), max_iterations=s.max_iterations,
            tolerance=s.tolerance, max_cuts=s.max_cuts, method=s.nonlinear,
            prefix=s.petsc_prefix, lu_package=s.lu_package, timer=m.timer,
            contact=m.contact, max_open_close=m.scene.contact.max_open_close,
        )
        self.stepper.trace_snap_backs = s.snap_back == "trace"
        self.stepper.on_substep = self._record_substep
        self.start()
        self._run_stepper(on_step)

    def _record_substep(self, t: float, x: Any) -> None:
        """One committed sub-step of a traced snap-back: its (delta, load) on the path.

        Collective (the measures reduce over the ranks); the sub-steps belong to the
        step after the last accepted one.
        """
        m = self.model
        with x.localForm() as loc:
            unknowns = np.array(loc.array, copy=True)
        self.snap_back_path.append({
            "step": self._last_step + 1, "time": t, "delta": m.measures.delta(unknowns),
            "load": m.measures.load(unknowns, t)})

    def record(self, state: CrackStepState | DynamicCrackState) -> Record:
        """The row of a step: the prescribed V and its force P go to the ledger."""
        m = self.model
        cohesive = m.cohesive
        assert cohesive is not None
        t = state.time
        self._last_step = state.step
        load = m.measures.load(state.unknowns, t)
        dissipated = cohesive.dissipated_energy()
        damaged, failed = cohesive.counts()
        contact = m.contact
        if contact is not None:  # its spring energy is in ``elastic`` (a stiffness term)
            dissipated += contact.friction_dissipation()
        row: dict[str, float] = {
            "step": state.step,
            "time": t,
            "delta": m.measures.delta(state.unknowns),
            "load": load,
            "elastic_energy": m.stiffness_energy(state.unknowns, t),
            "kinetic_energy": 0.0,
            "dissipated_energy": dissipated,
            "crack_length": cohesive.crack_tip_x(self.a0),
            "failed_springs": failed,
            "iterations": state.iterations,
            "cuts": state.cuts,
            "damaged_springs": damaged,
        }
        row.update(m.measures.extra(state.unknowns))
        if contact is not None:
            counts = contact.counts()
            row.update({
                "open_close": state.open_close,
                "contacts_closed": counts["sliding"] + counts["locked"],
                "penetration": contact.penetration(state.unknowns),
                "friction_dissipation": contact.friction_dissipation(),
            })
        return Record(row, controlled=(self.control.rate * t, load), unknowns=state.unknowns)

    def finish(self, summary: dict[str, Any], result: RunResult,
               out_dir: Path | None) -> None:
        """Crack length, dissipation, the guard's energy figures, solver counts."""
        super().finish(summary, result, out_dir)
        cohesive, hist = self.model.cohesive, result.history
        assert cohesive is not None
        if hist:
            last = hist[-1]
            summary["crack_length"] = last["crack_length"]
            summary["dissipated_energy"] = last["dissipated_energy"]
            # the dissipation of the springs not (yet) failed: the process zone ahead of
            # the crack tip (verification.dissipation compares D with G_c·B·advance)
            summary["process_zone_energy"] = cohesive.process_zone_energy()
            summary["energy_bound_ratio"] = self.guard.max_ratio
            summary["unstable_release"] = self.guard.unstable_release
        st = self.stepper
        if st is None:
            return
        summary["nonlinear_iterations"] = st.total_iterations
        summary["step_cuts"] = st.total_cuts
        summary["secant_fallbacks"] = st.fallbacks
        if hasattr(st, "traced"):
            summary["snap_back_traces"] = st.traced
        summary["snap_back_substeps"] = len(self.snap_back_path)
        if self.snap_back_path and out_dir is not None and self.model.comm.rank == 0:
            cols = ("step", "time", "delta", "load")
            write_csv(out_dir / "snap_back.csv", cols,
                      [[r[c] for c in cols] for r in self.snap_back_path])
        contact = self.model.contact
        if contact is not None:
            summary["contact"] = {
                "open_close_iterations": contact.open_close_iterations,
                "detections": contact.detections,
                "max_penetration": contact.max_penetration,
                "penetration_tolerance": contact.penetration_tolerance,
                "steps_over_penetration_tolerance": st.penetration_exceeded,
                "pattern_rebuilds": contact.pattern_rebuilds,
                "penalty_increases": contact.penalty_increases,
                "final_k_normal": contact.law.k_normal,
                "friction_dissipation": contact.friction_dissipation(),
                **contact.chatter_report(),
            }
        summary["newton_polishes"] = getattr(st, "polished", 0)
        summary["newton_tightening_solves"] = st.counters.tightening_solves
        if hasattr(st, "unpolished"):  # dynamic: secant states kept unpolished
            summary["unpolished_fallbacks"] = st.unpolished
            summary["newton_stall_accepts"] = st.stall_accepts
        if st.solver is not None:
            summary["factorizations"] = st.solver.factorizations
            summary["linear_solves"] = st.solver.solves
            summary["krylov_iterations"] = st.solver.krylov_iterations


class _DynamicCrackStepping(_CrackStepping):
    """Cohesive crack growth with inertia: DDA time steps (Eq. 8), cut at crack jumps.

    The base time step is ``t_end / loading.steps`` with ``t_end = max_delta / rate``, the
    same opening increments as the quasi-static run (``solver.dt`` is the linear DDA's
    fixed step and is not used here); steps are halved at crack jumps (``solver.max_cuts``).
    """

    def execute(self, on_step: Callable[[Any], None]) -> None:
        m, s = self.model, self.model.scene.solver
        assert m.cohesive is not None
        self.stepper = DynamicCrackStepper(
            m.system, m.cohesive, t_end=float(self.times[-1]), num_steps=len(self.times),
            dynamic_ratio=s.dynamic_ratio, max_iterations=s.max_iterations,
            tolerance=s.tolerance, max_cuts=s.max_cuts, prefix=s.petsc_prefix,
            lu_package=s.lu_package, timer=m.timer,
            contact=m.contact, max_open_close=m.scene.contact.max_open_close,
        )
        self.start()
        self._run_stepper(on_step)

    def record(self, state: DynamicCrackState) -> Record:  # type: ignore[override]
        rec = super().record(state)
        rec.row.update({"kinetic_energy": state.kinetic_energy,
                        "damped_energy": state.damped_energy, "dt": state.dt})
        return rec

    def finish(self, summary: dict[str, Any], result: RunResult,
               out_dir: Path | None) -> None:
        super().finish(summary, result, out_dir)
        st, hist = self.stepper, result.history
        if isinstance(st, DynamicCrackStepper):
            summary["dynamics"] = {
                "base_dt_ms": st.dt,
                "smallest_dt_ms": st.smallest_dt,
                "dynamic_ratio": st.ratio,
                "max_kinetic_energy": max((r["kinetic_energy"] for r in hist), default=0.0),
                "damped_energy": hist[-1]["damped_energy"] if hist else 0.0,
            }


class _ContactStepping(_CDBBMStepping):
    """Bodies in contact without cohesive springs (the blocks).

    DDA steps (or one static solve) with the open–close iteration. ``delta``/``delta_y``
    and ``load`` are the setup's (the tracked block's mean translation, the total normal
    contact force); the dissipated energy is the friction's. A dynamic run is held to its
    energy: the guard's *energy gain* check (:data:`~cdbbm_fx.run.guards.ENERGY_GAIN_TOLERANCE`).
    """

    def __init__(self, model: CDBBMModel) -> None:
        super().__init__(model)
        dynamic = model.scene.effects.inertia
        if dynamic:
            self.guard.energy_gain = ENERGY_GAIN_TOLERANCE
        self.columns = columns(CORE, ("delta_y",), CONTACT, ("cuts",),
                               ("damped_energy",) if dynamic else ())

    def execute(self, on_step: Callable[[Any], None]) -> None:
        from cdbbm_fx.stepping.contact import ContactStepper, compute_load_magnitude

        m, s = self.model, self.model.scene.solver
        assert m.contact is not None
        if self.guard.energy_gain is not None:  # moving the loads by the penetration tolerance
            self.guard.energy_floor = (m.contact.penetration_tolerance
                                       * compute_load_magnitude(m.system, s.t_end))
        self.stepper = ContactStepper(
            m.system, m.contact, dt=s.dt, t_end=s.t_end, dynamic_ratio=s.dynamic_ratio,
            max_open_close=m.scene.contact.max_open_close, max_cuts=s.max_cuts,
            prefix=s.petsc_prefix, lu_package=s.lu_package, timer=m.timer,
        )
        self.num_steps = self.stepper.num_steps
        self._run_stepper(on_step)

    def record(self, state: Any) -> Record:
        m = self.model
        contact = m.contact
        assert contact is not None
        u = m.measures.translation(state.unknowns)
        counts = contact.counts()
        friction = contact.friction_dissipation()
        row = {
            "step": state.step,
            "time": state.time,
            "delta": float(u[0]),
            "delta_y": float(u[1]),
            "load": contact.total_normal_force(),
            "elastic_energy": state.elastic_energy,
            "kinetic_energy": state.kinetic_energy,
            "dissipated_energy": friction,
            "friction_dissipation": friction,
            "open_close": state.open_close,
            "cuts": state.cuts,
            "contacts_closed": counts["sliding"] + counts["locked"],
            "penetration": contact.penetration(state.unknowns),
            "damped_energy": state.damped_energy,
        }
        return Record(row, work=state.external_work, unknowns=state.unknowns)

    def finish(self, summary: dict[str, Any], result: RunResult,
               out_dir: Path | None) -> None:
        super().finish(summary, result, out_dir)
        contact, st = self.model.contact, self.stepper
        assert contact is not None
        summary["contact"] = {
            "open_close_iterations": contact.open_close_iterations,
            "step_cuts": st.total_cuts if st is not None else 0,
            "chatter_cuts": st.chatter_cuts if st is not None else 0,
            "missed_contact_cuts": st.missed_contact_cuts if st is not None else 0,
            "max_penetration": contact.max_penetration,
            "penetration_tolerance": contact.penetration_tolerance,
            "pattern_rebuilds": contact.pattern_rebuilds,
            "penalty_increases": contact.penalty_increases,
            "final_k_normal": contact.law.k_normal,
            "friction_dissipation": contact.friction_dissipation(),
            "final_states": contact.counts(),
            **contact.chatter_report(),
        }
        if self.guard.energy_gain is not None:
            summary["energy_created"] = self.guard.energy_created
            summary["energy_scale"] = self.guard.energy_scale
