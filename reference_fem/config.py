# SPDX-License-Identifier: MIT
r"""Resolve and check everything the FE reference needs from a scene, before any solve.

:func:`create_fem_config` turns a validated :class:`cdbbm_fx.scene.Scene` into a
:class:`FEMConfig`: the element, the mesh lines, the interface law with its stiffness
(paper Eq. 32 per tributary area), the loading and the path-following settings. It is pure
Python and NumPy (no dolfinx, no MPI), so bad input fails here, with a message naming the
parameter, before a mesh is built.

What the FE reference runs is decided from the setup, not from a list of case names
(:func:`check_fem_capability`): one body on a rectangular, structured mesh, either

* **split along a crack path** (the beams, the TPB): a straight crack line across the
  whole domain, cohesive springs, a displacement-controlled load pattern; or
* **without a crack path** (the cantilever): the bulk only, no interface code at all
  (:mod:`reference_fem.bulk`), loaded by the setup's boundary tractions (load control,
  as the CDBBM) and held by its boundary supports, one linear solve.

Choices made here (also in ``docs/reference_fem.md``):

* Cells follow ``fem.element``: quadrilaterals for Q1/Q2, rectangles cut by one diagonal
  for P1/P2 (``mesh.type`` may be ``rect`` or ``triangle``; ``triangle`` with Q1/Q2 is an
  error). ``mesh.type = skew|file`` and ``mesh.distortion > 0`` are not supported.
* The crack line is any straight line of the domain normal to x or y, the setup's
  ``crack.line = (axis, position)`` (the beams' y = 0, the TPB's x = S/2), and the crack
  path must run along the whole of it (the split mesh cuts the domain in two), from low
  to high coordinate: pre-crack ``start .. precrack_end``, cohesive ``.. end``.
* Mesh lines are the specimen's (:class:`cdbbm_fx.specimens.Setup`) over the whole
  domain, also through the crack line, the pre-crack tip and every support, load and
  measured point (``L`` for the mid-span load): each segment between them gets
  ``round(length/spacing)`` equal cells (at least one). When the lines normal to the
  crack are symmetric about it (to round-off; every built-in specimen), the minus side's
  are the exact mirror image of the plus side's, so the split mesh is mirror-symmetric.
* Interface stiffness per area (Eq. 32, :math:`k_{r0} = E B r`, :math:`r = w/h` per
  tributary area :math:`w B`): :math:`K_{n0} = E/\\Delta`, :math:`K_{s0} = G/\\Delta`
  with :math:`\\Delta` the setup's ``interface_spacing``, the cell size normal to the crack
  line next to it (the beams' row height Δy, the TPB's column width at mid-span; the FE
  mesh's own row there is the same, checked), and for an orthotropic ply the modulus
  normal to the crack (E2 for the beams) and G12: the rule the CDBBM uses
  (:meth:`cdbbm_fx.laws.elastic.ElasticLaw.interface_stiffness`).
  ``fem.interface_stiffness = K > 0`` sets :math:`K_{n0} = K` and
  :math:`K_{s0} = K\\,G/E` (the ratio of Eq. 32 is kept).
* Contact penalty per area on pre-cracked and failed pairs: :math:`K_{n0}` (the law's
  compression stiffness, so intact and failed pairs resist closing alike).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
import numpy.typing as npt

from cdbbm_fx.laws.bilinear import MixedModeCriterion, MixedModeLaw, ModeMix
from cdbbm_fx.laws.elastic import ElasticLaw, create_elastic_law
from cdbbm_fx.scene import Scene, SceneError
from cdbbm_fx.specimens import CrackPath, PointSupport, Setup

__all__ = [
    "MUMPS_ORDERING",
    "Control",
    "FEMConfig",
    "apply_lu_defaults",
    "check_fem_capability",
    "create_fem_config",
    "node_points",
]

_ELEMENTS = {"Q1": ("quadrilateral", 1), "Q2": ("quadrilateral", 2),
             "P1": ("triangle", 1), "P2": ("triangle", 2)}


#: MUMPS's fill-reducing ordering (ICNTL(7)) of the FE's crack runs
#: (:func:`reference_fem.problem.create_problem`; the one solve of a bulk-only run keeps
#: MUMPS's choice): 2, approximate minimum fill. The specimens' meshes are long and thin
#: (100 × 3 mm beams), where a minimum-degree ordering fills less than the nested
#: dissection MUMPS picks by itself (METIS). Measured on a Q2 beam of 40 050 unknowns:
#: 3.8 M factor entries instead of 5.1 M, factorization 0.13 s instead of 0.27 s; on the
#: default FE MMB (85 factorizations) 16.4 → 11.7 s of CPU, the load history the same to
#: 1e-8 of the peak.
MUMPS_ORDERING = 2


def apply_lu_defaults(config: FEMConfig) -> None:
    """Put :data:`MUMPS_ORDERING` in PETSc's options under the FE's prefix.

    Only when the LU is MUMPS's and the options database does not set an ordering already
    (``-cdbbm_fem_mat_mumps_icntl_7 5`` on the command line or in ``PETSC_OPTIONS`` still
    chooses another).
    """
    from petsc4py import PETSc

    name = f"{config.petsc_prefix}mat_mumps_icntl_7"
    options = PETSc.Options()
    if config.lu_package == "mumps" and not options.hasName(name):
        options[name] = MUMPS_ORDERING


class Control(Enum):
    """Load control of the FE run (``fem.control``)."""

    ARC_LENGTH = "arc_length"
    """Path-following: displacement control until the interface dissipates, then
    dissipation-based arc-length control (traces snap-backs)."""
    DISPLACEMENT = "displacement"
    """Load-point displacement control throughout (cannot pass a snap-back)."""


@dataclass(frozen=True)
class FEMConfig:
    """Everything a FE run needs, resolved from a scene (lengths mm, forces N, MPa).

    Attributes:
        case: The case name (for the summary).
        setup: The specimen's method-neutral setup (supports, loads, crack path).
        element: ``"Q1"``, ``"Q2"``, ``"P1"`` or ``"P2"``.
        cell: ``"quadrilateral"`` or ``"triangle"``.
        degree: Polynomial degree of the displacement space (1 or 2).
        plane: ``"stress"`` or ``"strain"``.
        elastic: The bulk's elastic law (isotropic or orthotropic,
            :mod:`cdbbm_fx.laws.elastic`).
        E: The reference modulus (MPa): Young's modulus, or a ply's largest (with B and
            h, the scale of Newton's force floor).
        nu: Poisson's ratio (-) of an isotropic material (a ply: ν12).
        thickness: Out-of-plane thickness B (mm).
        length: Extent of the domain in x (mm): the beams' 2L, the TPB's span S.
        half_height: Half the extent of the domain in y (mm): the beams' arm thickness
            h, the TPB's H/2, the cantilever's h/2 (with E and B, the scale of Newton's
            force floor).
        a0: End of the pre-crack along the crack line (mm): the beams' a0 from x = 0,
            the TPB's notch depth from y = 0; 0 without a crack path.
        x_lines: Mesh lines in x of the whole domain, shape ``(nx + 1,)`` (mm).
        y_lines: Mesh lines in y of the whole domain, shape ``(ny + 1,)`` (mm).
        law: Interface law per unit area (shared with the CDBBM, :mod:`cdbbm_fx.laws.bilinear`),
            or None for a setup without a crack path (no interface is built).
        contact_stiffness: Compressive penalty per area on pre-cracked pairs (N/mm³; 0
            without a crack path).
        control: Requested load control.
        steps: Target number of steps ``fem.steps``.
        max_iterations: Newton iterations per attempt.
        tolerance: Relative residual tolerance of Newton.
        max_cuts: Step cuts allowed per step.
        max_delta: Final load-point quantity Δ (mm).
        rate: Loading rate (mm/ms), for the pseudo-time ``delta / rate``.
        fracture_energy: Energy per area used to size arc-length steps (N/mm).
        lu_package: PETSc direct solver package.
        petsc_prefix: Options prefix of the linear solver.
        every: Write a history row every ``every`` accepted steps.
    """

    case: str
    setup: Setup
    element: str
    cell: str
    degree: int
    plane: str
    elastic: ElasticLaw
    E: float
    nu: float
    thickness: float
    length: float
    half_height: float
    a0: float
    x_lines: npt.NDArray[np.float64]
    y_lines: npt.NDArray[np.float64]
    law: MixedModeLaw | None
    contact_stiffness: float
    control: Control
    steps: int
    max_iterations: int
    tolerance: float
    max_cuts: int
    max_delta: float
    rate: float
    fracture_energy: float
    lu_package: str
    petsc_prefix: str
    every: int

    @property
    def has_interface(self) -> bool:
        """Whether the mesh is split along a crack path with cohesive node pairs."""
        return self.law is not None

    @property
    def half_span(self) -> float:
        """L, half the extent of the domain in x (mm)."""
        return 0.5 * self.length

    @property
    def crack_line(self) -> tuple[int, float]:
        """``(axis, position)`` of the crack line: the coordinate ``axis`` is constant on it."""
        assert self.setup.crack is not None
        return self.setup.crack.line

    @property
    def along_lines(self) -> npt.NDArray[np.float64]:
        """Mesh lines along the crack line, ``(n + 1,)`` (mm): the columns of the split mesh."""
        return self.y_lines if self.crack_line[0] == 0 else self.x_lines

    @property
    def side_lines(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Mesh lines normal to the crack line on its two sides (mm).

        Returns:
            ``(plus, minus)``: the lines with coordinate ``axis`` at and above the crack
            line, increasing, and those at and below it, decreasing; each starts at the
            crack line's position.
        """
        axis, position = self.crack_line
        lines = self.x_lines if axis == 0 else self.y_lines
        return lines[lines >= position], lines[lines <= position][::-1]

    @property
    def num_cells(self) -> int:
        """Number of cells of the whole specimen (both sides)."""
        per_rect = 2 if self.cell == "triangle" else 1
        return per_rect * (self.x_lines.size - 1) * (self.y_lines.size - 1)

    @property
    def row_height(self) -> float:
        """Actual cell size Δ normal to the crack line next to it, plus side (mm).

        The beams' row height Δy, the TPB's column width at mid-span; Eq. 32's
        :math:`K_{n0} = E/Δ`.
        """
        plus, _ = self.side_lines
        return float(plus[1] - plus[0])

    @property
    def arc_length_energy(self) -> float:
        """Nominal dissipation per arc-length step (N·mm).

        The energy to advance the crack by ``ligament / fem.steps`` at ``fracture_energy``
        (the ligament is the setup's cohesive path, ``end - precrack_end``).
        """
        return self.fracture_energy * self.thickness * self.setup.ligament / self.steps

    def describe_mesh(self) -> dict[str, float | int]:
        """The mesh for the run summary: cells in x and y, largest spacings (mm)."""
        out: dict[str, float | int] = {
            "nx": int(self.x_lines.size - 1), "ny": int(self.y_lines.size - 1),
            "dx": float(np.max(np.diff(self.x_lines))),
            "dy": float(np.max(np.diff(self.y_lines)))}
        if self.has_interface:
            out["interface_spacing"] = self.row_height
        return out


def _law(scene: Scene, elastic: ElasticLaw, spacing_key: str) -> tuple[MixedModeLaw, float]:
    """The interface law with Eq. 32's stiffness for the setup's ``interface_spacing``."""
    c, f, setup = scene.cohesive, scene.fem, scene.setup
    dy, axis = setup.interface_spacing, setup.interface_normal_axis
    modulus, shear_modulus = elastic.interface_moduli(axis)
    if f.interface_stiffness > 0.0:
        kn = f.interface_stiffness
        ks = kn * shear_modulus / modulus
        source = f"fem.interface_stiffness = {kn:g} N/mm^3"
    else:
        kn, ks = elastic.interface_stiffness(dy, axis)  # Eq. 32, the CDBBM's rule too
        source = f"Eq. 32, K_n0 = {modulus:g} MPa / {dy:g} mm = {kn:g} N/mm^3"
    try:
        law = MixedModeLaw.from_parameters(
            sigma_c=c.sigma_c, tau_c=c.tau_c, G_Ic=c.G_Ic, G_IIc=c.G_IIc,
            normal_stiffness=kn, shear_stiffness=ks,
            criterion=MixedModeCriterion.from_name(c.criterion),
            compression_after_failure=True, coupled=c.mixed_mode == "coupled",
            bk_eta=c.bk_eta, mode_mix=ModeMix.from_name(c.mode_mix),
        )
    except ValueError as err:
        raise SceneError(
            f"cohesive law with {source} ({spacing_key} or fem.interface_stiffness) and "
            f"cohesive.sigma_c/tau_c/G_Ic/G_IIc is invalid: {err}"
        ) from err
    return law, kn


def check_fem_capability(scene: Scene) -> None:
    """Raise :class:`SceneError` naming the parameter if the FE reference cannot run ``scene``.

    A capability check on the scene and its setup (module docstring), run before any
    mesh: one body on the specimen's own structured mesh, quasi-static, without body or
    point forces; either a crack path with cohesive springs under a displacement-controlled
    load, or no crack path, no contact, loaded by boundary tractions.
    """
    m, e, setup = scene.mesh, scene.effects, scene.setup
    if m.type not in ("rect", "triangle"):
        raise SceneError(
            f"mesh.type = {m.type!r} is not supported by --method fem: use 'rect' or "
            "'triangle' (the FE mesh is structured, split along the crack plane if any)"
        )
    if setup.blocks is not None:
        raise SceneError(
            f"--method fem: case {scene.case!r} has separate bodies meeting only by contact "
            "(geometry.blocks); the FE reference models one body"
        )
    if setup.x_breaks is None or setup.y_breaks is None:  # pragma: no cover - file meshes
        raise SceneError(f"--method fem: case {scene.case!r} has no rectangular mesh lines "
                         "(the FE reference builds a structured mesh)")
    if m.distortion > 0.0:
        raise SceneError(
            f"mesh.distortion = {m.distortion:g} is not supported by --method fem "
            "(the split mesh must have coincident interface nodes); set it to 0"
        )
    if m.type == "triangle" and scene.fem.element.startswith("Q"):
        raise SceneError(
            f"mesh.type = 'triangle' needs fem.element = P1 or P2, got "
            f"fem.element = {scene.fem.element!r}"
        )
    for name in ("inertia", "gravity"):
        if getattr(e, name):
            raise SceneError(
                f"effects.{name} = true is not supported by --method fem (the FE reference "
                "is quasi-static without body forces)"
            )
    if scene.loading.point_loads:
        raise SceneError("loading.point_loads is not supported by --method fem")
    if setup.crack is None:  # the bulk only (reference_fem.bulk)
        if e.contact:  # pragma: no cover - no built-in specimen asks for it
            raise SceneError("effects.contact = true without a crack path is not supported "
                             "by --method fem (contact is on split crack faces only)")
        if setup.control is not None:  # pragma: no cover - no built-in specimen has one
            raise SceneError(f"--method fem: case {scene.case!r} has a displacement-"
                             "controlled load but no crack path; the FE reference runs a "
                             "bulk-only scene under its boundary tractions")
        return
    if not e.cohesive:
        raise SceneError(
            "effects.cohesive = false: the FE reference models the crack plane with "
            "cohesive node-pair springs; set effects.cohesive = true"
        )
    if scene.contact.friction_angle > 0.0:
        raise SceneError(
            f"contact.friction_angle = {scene.contact.friction_angle:g}: the FE contact "
            "penalty is frictionless; set it to 0"
        )


def node_points(setup: Setup) -> list[tuple[float, float]]:
    """Points that must be mesh vertices: supports, load and measured points."""
    points = [s.point for s in setup.supports if isinstance(s, PointSupport)]
    if setup.control is not None:
        points += [v.point for v in setup.control.pattern]
    for values in (setup.delta or (), *setup.measures.values()):
        points += [v.point for v in values]
    return points


def _mirror_sides(
    lines: npt.NDArray[np.float64], position: float, tol: float
) -> npt.NDArray[np.float64]:
    r"""``lines`` with the minus side replaced by the plus side's mirror image, if symmetric.

    Lines symmetric about ``position`` to ``tol`` become exactly symmetric,
    :math:`p - (l - p)` for each line :math:`l \ge p`; others are returned unchanged.
    """
    plus = lines[lines >= position]
    minus = lines[lines <= position][::-1]
    if plus.size != minus.size or not np.allclose(plus - position, position - minus,
                                                  rtol=0.0, atol=tol):
        return lines
    return np.concatenate([(position - (plus - position))[:0:-1], plus])


def _crack_path(scene: Scene) -> CrackPath:
    """The setup's crack path, checked against what the split mesh can represent."""
    setup = scene.setup
    crack = setup.crack
    if setup.x_breaks is None or setup.y_breaks is None or crack is None:
        raise SceneError(f"--method fem: case {scene.case!r} has no straight crack line on "
                         "a rectangular mesh (the FE reference splits its mesh along one)")
    if setup.control is None:
        raise SceneError(f"--method fem: case {scene.case!r} has no displacement-controlled "
                         "load (the FE reference traces a displacement-controlled path)")
    axis, position = crack.line
    along = crack.along
    lo, hi = setup.domain[along], setup.domain[along + 2]
    lo_n, hi_n = setup.domain[axis], setup.domain[axis + 2]
    tol = 1e-9 * (hi - lo)
    if not lo_n < position < hi_n:
        raise SceneError(f"--method fem: the crack line {'xy'[axis]} = {position:g} must "
                         "lie inside the domain")
    if abs(crack.start - lo) > tol or abs(crack.end - hi) > tol:
        raise SceneError(
            f"--method fem: the crack path {crack.start:g} .. {crack.end:g} must span the "
            f"whole crack line {'xy'[axis]} = {position:g}, {lo:g} .. {hi:g} [mm] (the split "
            "mesh cuts the domain in two; a path ending inside it is not supported)")
    a0 = crack.precrack_end
    if not crack.start < a0 < crack.end:
        raise SceneError(f"geometry.a0 = {a0:g} (the pre-crack's end) must satisfy "
                         f"{crack.start:g} < a0 < {crack.end:g} [mm] for --method fem")
    return crack


def _split_lines(
    scene: Scene, crack: CrackPath
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Mesh lines ``(x, y)`` of the split mesh (:func:`create_fem_config`), checked."""
    setup, m = scene.setup, scene.mesh
    axis, position = crack.line
    along = crack.along
    a0 = crack.precrack_end
    spacing_key, spacing = ("mesh.dx", m.dx) if along == 0 else ("mesh.dy", m.dy)
    if spacing > min(a0 - crack.start, crack.end - a0):
        raise SceneError(
            f"{spacing_key} = {spacing:g} is larger than the pre-crack a0 = {a0:g} or the "
            f"ligament {crack.end - a0:g} [mm]"
        )
    points = node_points(setup)
    through = {along: [a0], axis: [position]}
    lines: list[npt.NDArray[np.float64]] = []
    for k in (0, 1):
        found = setup.lines(k, through=[*through[k], *(p[k] for p in points)])
        assert found is not None  # both breaks exist (checked by _crack_path)
        lines.append(found)
    normal = lines[axis]
    if not np.any(normal == position):  # pragma: no cover - Setup.lines keeps its breaks
        raise SceneError(f"the crack line {'xy'[axis]} = {position:g} is not a mesh line")
    lines[axis] = _mirror_sides(normal, position, 1e-9 * float(normal[-1] - normal[0]))
    plus = lines[axis][lines[axis] >= position]
    dy = float(plus[1] - plus[0])
    if abs(dy - setup.interface_spacing) > 1e-9 * dy:  # pragma: no cover - specimen bug
        raise SceneError(f"the FE mesh's cell size {dy:g} mm next to the crack differs from "
                         f"the setup's interface_spacing {setup.interface_spacing:g} mm")
    return lines[0], lines[1]


def create_fem_config(scene: Scene) -> FEMConfig:
    """Resolve and check the FE settings of ``scene`` (no dolfinx, no MPI).

    The mesh lines are the setup's over the whole domain, also through every support,
    load and measured point (nodal loads and supports need vertices there) and, with a
    crack path, through the crack line and the pre-crack tip; lines symmetric about the
    crack line are made exactly symmetric. Without a crack path there is no interface
    law (``law = None``) and the load is the setup's tractions (:mod:`reference_fem.bulk`).

    Args:
        scene: A validated scene of a specimen the FE reference runs.

    Returns:
        The resolved configuration.

    Raises:
        SceneError: If the scene asks for something the FE reference does not support, or
            its values give an invalid interface law; the message names the parameter.
    """
    check_fem_capability(scene)
    setup = scene.setup
    g, f = scene.geometry, scene.fem
    elastic = create_elastic_law(scene.material)
    law: MixedModeLaw | None = None
    a0, contact_stiffness = 0.0, 0.0
    max_delta, rate = scene.loading.max_delta, scene.loading.rate
    if setup.crack is None:
        points = node_points(setup)
        x_found, y_found = (setup.lines(k, through=[p[k] for p in points]) for k in (0, 1))
        assert x_found is not None and y_found is not None  # checked: rectangular
        x_lines, y_lines = x_found, y_found
    else:
        crack = _crack_path(scene)
        x_lines, y_lines = _split_lines(scene, crack)
        a0 = crack.precrack_end
        law, kn = _law(scene, elastic,
                       "mesh.dx or mesh.fine_dx" if crack.line[0] == 0 else "mesh.dy")
        if not math.isfinite(kn) or kn <= 0.0:  # pragma: no cover - guarded by the law
            raise SceneError(f"interface stiffness {kn!r} must be positive")
        contact_stiffness = law.effective_compression_stiffness
        assert setup.control is not None  # checked by _crack_path
        max_delta, rate = setup.control.max_delta, setup.control.rate
    cell, degree = _ELEMENTS[f.element]
    x0, y0, x1, y1 = setup.domain
    return FEMConfig(
        case=scene.case,
        setup=setup,
        element=f.element,
        cell=cell,
        degree=degree,
        plane=scene.material.plane,
        elastic=elastic,
        E=elastic.reference_modulus,
        nu=elastic.nu,
        thickness=g.thickness,
        length=x1 - x0,
        half_height=0.5 * (y1 - y0),
        a0=a0,
        x_lines=x_lines,
        y_lines=y_lines,
        law=law,
        contact_stiffness=contact_stiffness,
        control=Control(f.control),
        steps=f.steps,
        max_iterations=f.max_iterations,
        tolerance=f.tolerance,
        max_cuts=f.max_cuts,
        max_delta=max_delta,
        rate=rate,
        fracture_energy=setup.fracture_energy,
        lu_package=scene.solver.lu_package,
        petsc_prefix=f"{scene.solver.petsc_prefix}fem_",
        every=scene.output.every,
    )
