# SPDX-License-Identifier: MIT
"""The CDBBM model: builds only the terms a scene calls for, runs them, writes the results.

Pipeline (DESIGN.md §1): scene → mesh and tags → sub-block context → terms → system →
static solve or DDA time stepping → ``history.csv`` rows as the run goes → summary.
"""

from __future__ import annotations

import math
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ._compat import import_dolfinx, versions
from ._mpi import allreduce_array
from .context import SubBlockContext, create_context
from .history import HistoryWriter, write_csv, write_json_atomic
from .meshing import create_mesh
from .post import PointDisplacement
from .scene import Scene, SceneError
from .stepping import DDAStepper, StepState, solve_static
from .system import SubBlockSystem, TermTimer
from .terms import (
    BodyForceTerm,
    BondingTerm,
    ElasticityTerm,
    FixedPointTerm,
    InertiaTerm,
    PointLoadTerm,
    TermBase,
    TractionTerm,
    create_bonding_springs,
)
from .terms.fixed_points import create_fixed_points

__all__ = ["HISTORY_COLUMNS", "CDBBMModel", "RunResult", "run_scene"]

HISTORY_COLUMNS = (
    "step",
    "time",
    "delta",
    "load",
    "external_work",
    "elastic_energy",
    "kinetic_energy",
    "damped_energy",
)


@dataclass
class RunResult:
    """What a run produced (on every rank).

    Attributes:
        summary: The ``summary.json`` content.
        history: One dict per accepted step (the ``history.csv`` rows).
        deflection: Mid-line ``(x, v)`` rows for beam cases [mm], or None.
        unknowns: Final local DOF array of the sub-block unknowns (this rank), or None.
    """

    summary: dict[str, Any]
    history: list[dict[str, float]] = field(default_factory=list)
    deflection: npt.NDArray[np.float64] | None = None
    unknowns: npt.NDArray[np.float64] | None = None


class _Interrupted(Exception):
    pass


def _load_factor(scene: Scene) -> Callable[[float], float]:
    ramp = scene.loading.ramp_time
    if not scene.effects.inertia or ramp <= 0.0:
        return lambda t: 1.0
    return lambda t: min(1.0, t / ramp)


class CDBBMModel:
    """A CDBBM model of a scene.

    Args:
        scene: The validated scene.
        comm: MPI communicator (default ``COMM_WORLD``).

    Example::

        from cdbbm_fx.scene import create_scene
        result = CDBBMModel(create_scene("cantilever")).run(Path("out"))
    """

    def __init__(self, scene: Scene, comm: Any = None) -> None:
        if scene.definition.available:
            raise SceneError(f"case {scene.case} cannot run yet: {scene.definition.available}")
        import_dolfinx()
        from mpi4py import MPI

        self.scene = scene
        self.comm = MPI.COMM_WORLD if comm is None else comm
        self.timer = TermTimer()
        t0 = time.perf_counter()
        self.mesh_data = create_mesh(scene, self.comm)
        self.ctx: SubBlockContext = create_context(scene, self.mesh_data)
        self.timer.add("setup:mesh", time.perf_counter() - t0)
        t0 = time.perf_counter()
        self.load_factor = _load_factor(scene)
        self.terms = self._create_terms()
        self.timer.add("setup:terms", time.perf_counter() - t0)
        self.system = SubBlockSystem(self.ctx, self.terms, self.timer)

    # -- terms ------------------------------------------------------------------------------
    def _create_terms(self) -> list[TermBase]:
        """Only the terms whose effect the scene calls for (DESIGN.md §1)."""
        ctx, scene = self.ctx, self.scene
        E, B = scene.material.E, scene.geometry.thickness
        terms: list[TermBase] = [ElasticityTerm(ctx)]
        terms.append(BondingTerm(ctx, create_bonding_springs(ctx)))
        fixed_tag, loaded_tag = self.mesh_data.fixed_tag, self.mesh_data.loaded_tag
        prescribed = self._prescribed_root() if scene.supports.type == "timoshenko" else None
        terms.append(
            FixedPointTerm(
                ctx,
                create_fixed_points(ctx, fixed_tag, scene.supports.stiffness * E * B),
                prescribed,
            )
        )
        if scene.loading.tip_load != 0.0:
            terms.append(
                TractionTerm(
                    ctx,
                    tag=loaded_tag,
                    total_load=scene.loading.tip_load,
                    distribution=scene.loading.distribution,
                    load_factor=self.load_factor,
                )
            )
        if scene.loading.point_loads:
            terms.append(
                PointLoadTerm(ctx, np.array(scene.loading.point_loads), self.load_factor)
            )
        if scene.effects.inertia:
            terms.append(InertiaTerm(ctx))
        if scene.effects.gravity:
            terms.append(BodyForceTerm(ctx, self.load_factor))
        return terms

    def _prescribed_root(
        self,
    ) -> Callable[[npt.NDArray[np.float64], float], npt.NDArray[np.float64]]:
        """Timoshenko's root displacements u(0, y) (scaled by λ(t)) for supports.type."""
        from verification.analytic import timoshenko_cantilever_displacement

        s = self.scene
        if s.mesh.type == "file":
            raise SceneError("supports.type = 'timoshenko' needs the built-in cantilever mesh")
        kw = dict(
            P=s.loading.tip_load, L=s.geometry.length, h=s.geometry.height,
            E=s.material.E, nu=s.material.nu, B=s.geometry.thickness,
        )
        if s.material.plane != "stress":
            raise SceneError("supports.type = 'timoshenko' is the plane-stress solution: "
                             "set material.plane = stress")
        factor = self.load_factor

        def prescribed(points: npt.NDArray[np.float64], t: float) -> npt.NDArray[np.float64]:
            ux, uy = timoshenko_cantilever_displacement(points[:, 0], points[:, 1], **kw)
            return factor(t) * np.column_stack([ux, uy])

        return prescribed

    # -- measured quantities ------------------------------------------------------------
    def _beam_line(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Root and tip points of the beam's mid-line [mm] (centres of the tagged edges)."""
        bnd = self.ctx.topology.boundary
        ends = []
        for tag in (self.mesh_data.fixed_tag, self.mesh_data.loaded_tag):
            pts = bnd.points[bnd.tags == tag].reshape(-1, 2)
            lo = allreduce_array(
                self.comm, pts.min(axis=0) if pts.size else np.full(2, np.inf), "min"
            )
            hi = allreduce_array(
                self.comm, pts.max(axis=0) if pts.size else np.full(2, -np.inf), "max"
            )
            ends.append(0.5 * (lo + hi))
        return ends[0], ends[1]

    # -- run --------------------------------------------------------------------------------
    def run(self, out_dir: Path | None = None, *, progress: bool = False) -> RunResult:
        """Run the scene; write ``history.csv``, ``summary.json`` (and ``deflection.csv``).

        Args:
            out_dir: Output folder (created); None writes nothing.
            progress: Print a line per step with an ETA on rank 0 (dynamic runs).

        Returns:
            The run's summary, history and deflection line.
        """
        scene, comm = self.scene, self.comm
        rank0 = comm.rank == 0
        t_start = time.perf_counter()
        if out_dir is not None and rank0:
            out_dir.mkdir(parents=True, exist_ok=True)
        root, tip = self._beam_line()
        tip_probe = PointDisplacement(self.ctx, tip[None, :])
        writer = HistoryWriter(
            out_dir / "history.csv" if (out_dir is not None and rank0) else None,
            HISTORY_COLUMNS,
        )
        summary = self._summary_head()
        summary["status"] = "running"
        if out_dir is not None and rank0:
            write_json_atomic(out_dir / "summary.json", summary)
        result = RunResult(summary)
        tip_load = scene.loading.tip_load
        fields = None
        if out_dir is not None and scene.output.fields:
            from .fields import FieldWriter

            comm.Barrier()  # the folder exists before every rank opens the file
            fields = FieldWriter(self.ctx, out_dir / "fields.xdmf")

        def on_step(state: StepState) -> None:
            v_tip = float(tip_probe.compute(state.unknowns)[0, 1])
            row = {
                "step": state.step,
                "time": state.time,
                "delta": v_tip,
                "load": tip_load * self.load_factor(state.time),
                "external_work": state.external_work,
                "elastic_energy": state.elastic_energy,
                "kinetic_energy": state.kinetic_energy,
                "damped_energy": state.external_work - state.elastic_energy
                - state.kinetic_energy,
            }
            if not all(math.isfinite(float(v)) for v in row.values()):
                raise FloatingPointError(f"step {state.step}: non-finite value in {row}")
            result.history.append(row)
            if state.step % scene.output.every == 0:
                writer.append(row)
                if fields is not None:
                    fields.write(state.unknowns, state.time)
            if progress and rank0 and stepper is not None:
                elapsed = time.perf_counter() - t_start
                eta = elapsed / state.step * (stepper.num_steps - state.step)
                print(f"  step {state.step}/{stepper.num_steps} t={state.time:.4g} ms "
                      f"delta={v_tip:.6g} mm  ETA {eta:.1f} s", flush=True)

        status = "completed"
        stepper: DDAStepper | None = None
        previous = signal.getsignal(signal.SIGTERM)

        def _terminate(signum: int, frame: Any) -> None:
            raise _Interrupted()

        if rank0 or comm.size == 1:
            signal.signal(signal.SIGTERM, _terminate)
        final: StepState | None = None
        try:
            s = scene.solver
            if scene.effects.inertia:
                stepper = DDAStepper(
                    self.system, dt=s.dt, t_end=s.t_end, dynamic_ratio=s.dynamic_ratio,
                    prefix=s.petsc_prefix, lu_package=s.lu_package, timer=self.timer,
                )
                final = stepper.run(on_step)
            else:
                final = solve_static(
                    self.system, prefix=s.petsc_prefix, lu_package=s.lu_package,
                    timer=self.timer,
                )
                on_step(final)
        except (KeyboardInterrupt, _Interrupted):
            status = "interrupted"
        except Exception as err:
            status = "failed"
            summary["error"] = f"{type(err).__name__}: {err}"
            self._finish(summary, result, final, root, tip, status, out_dir, t_start)
            writer.close()
            raise
        finally:
            signal.signal(signal.SIGTERM, previous)
            writer.close()
            if fields is not None:
                fields.close()
        self._finish(summary, result, final, root, tip, status, out_dir, t_start)
        return result

    def _summary_head(self) -> dict[str, Any]:
        ctx = self.ctx
        num_cells = ctx.msh.topology.index_map(2).size_global
        return {
            "case": self.scene.case,
            "method": "cdbbm",
            "source": self.scene.source,
            "parameters": self.scene.parameters(),
            "mpi_ranks": self.comm.size,
            "sub_blocks": num_cells,
            "unknowns": num_cells * 6,
            "cell_type": ctx.msh.topology.cell_name(),
            "versions": versions(),
            "terms": {t.name: t.describe() for t in self.terms},
        }

    def _finish(
        self,
        summary: dict[str, Any],
        result: RunResult,
        final: StepState | None,
        root: npt.NDArray[np.float64],
        tip: npt.NDArray[np.float64],
        status: str,
        out_dir: Path | None,
        t_start: float,
    ) -> None:
        rank0 = self.comm.rank == 0
        hist = result.history
        summary["status"] = status
        summary["steps"] = len(hist)
        summary["peak_load"] = max((abs(r["load"]) for r in hist), default=0.0)
        if hist:
            summary["final"] = dict(hist[-1])
            summary["tip_deflection"] = hist[-1]["delta"]
        if final is not None:
            result.unknowns = final.unknowns
            energies = {
                t.name: self.comm.allreduce(t.energy(final.unknowns, final.time))
                for t in self.terms
                if t.operator.value == "stiffness"
            }
            summary["strain_energy_by_term"] = energies
            npts = self.scene.output.deflection_points
            xs = np.linspace(0.0, 1.0, npts)[:, None] * (tip - root)[None, :] + root[None, :]
            line = PointDisplacement(self.ctx, xs).compute(final.unknowns)
            result.deflection = np.column_stack([xs[:, 0], line[:, 1]])
            if out_dir is not None and rank0:
                write_csv(out_dir / "deflection.csv", ("x", "v"), result.deflection.tolist())
        summary.update(self._reference(summary.get("tip_deflection")))
        timings = self.timer.max_over_ranks(self.comm)
        summary["wall_time_s"] = time.perf_counter() - t_start + sum(
            v for k, v in timings.items() if k.startswith("setup:")
        )
        summary["timings_s"] = timings
        if out_dir is not None and rank0:
            write_json_atomic(out_dir / "summary.json", summary)
        self.comm.Barrier()  # every rank returns after the files are complete

    def _reference(self, tip: float | None) -> dict[str, Any]:
        """Timoshenko's tip deflection and the relative error, for the built-in cantilever."""
        s = self.scene
        if s.case != "cantilever" or s.mesh.type == "file" or tip is None:
            return {}
        if s.material.plane != "stress" or s.effects.gravity or s.loading.point_loads:
            return {}
        from verification.analytic import timoshenko_tip_deflection

        exact = float(
            timoshenko_tip_deflection(
                P=s.loading.tip_load, L=s.geometry.length, h=s.geometry.height,
                E=s.material.E, nu=s.material.nu, B=s.geometry.thickness,
            )
        )
        return {
            "reference": {
                "name": "Timoshenko (plane stress, parabolic end shear)",
                "tip_deflection": exact,
                "relative_error": (tip - exact) / exact if exact else None,
            }
        }


def run_scene(scene: Scene, out_dir: Path | None = None, *, progress: bool = False) -> RunResult:
    """Build the CDBBM model of ``scene`` and run it (convenience)."""
    return CDBBMModel(scene).run(out_dir, progress=progress)
