# SPDX-License-Identifier: MIT
"""Scenes: a validated, method-neutral description of one run.

A :class:`Scene` holds the parameter sections of :mod:`cdbbm_fx.params` for one case
(built-in name or a scene TOML file) with every value resolved and checked. It knows nothing
about the CDBBM or the finite-element reference; both build their models from it.

Sources of a scene, later ones overriding earlier ones:

1. the built-in case's defaults (:data:`CASES`);
2. a scene TOML file (``case = "cantilever"`` picks the defaults, tables set sections);
3. dotted overrides such as ``material.E=70000`` (``cdbbm run ... --set``).

Scene files are parsed with :mod:`tomllib` only: they cannot run code.
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .params import (
    SECTIONS,
    Bonding,
    Cohesive,
    Contact,
    Effects,
    FEMSettings,
    Geometry,
    Loading,
    Material,
    MeshParams,
    Output,
    ParameterError,
    Regions,
    SectionBase,
    Solver,
    Supports,
    suggest,
)

__all__ = [
    "CASES",
    "CaseDefinition",
    "Scene",
    "SceneError",
    "create_scene",
    "load_scene_file",
    "msh_physical_groups",
    "parse_overrides",
]


class SceneError(ParameterError):
    """A scene (case, file or override) is invalid; the message names the field."""


_SECTION_BY_NAME: dict[str, type[SectionBase]] = {s.section: s for s in SECTIONS}


@dataclass(frozen=True)
class CaseDefinition:
    """A built-in case: its defaults and the parameters it accepts.

    Attributes:
        name: Case name, as given to ``cdbbm run``.
        title: One-line description.
        keys: Dotted parameter names the case accepts (``section.*`` for a whole section).
        defaults: Case values that differ from the section defaults.
        available: Empty when the CDBBM can run the case; otherwise why it cannot yet
            (the FE reference decides for itself which cases it runs).
    """

    name: str
    title: str
    keys: tuple[str, ...]
    defaults: Mapping[str, Any] = field(default_factory=dict)
    available: str = ""

    def accepts(self, key: str) -> bool:
        """Whether the dotted ``key`` is a parameter of this case."""
        section = key.split(".", 1)[0]
        return key in self.keys or f"{section}.*" in self.keys

    def all_keys(self) -> list[str]:
        """Every dotted parameter name of the case, in section order."""
        out = []
        for section in SECTIONS:
            for name in section.field_names():
                key = f"{section.section}.{name}"
                if self.accepts(key):
                    out.append(key)
        return out


_COMMON = (
    "material.*",
    "mesh.*",
    "regions.*",
    "bonding.*",
    "solver.*",
    "output.*",
    "effects.inertia",
    "effects.gravity",
    "loading.gravity",
    "loading.ramp_time",
    "loading.point_loads",
    "fem.*",
)

_FRACTURE = (
    *_COMMON,
    "geometry.length",
    "geometry.half_height",
    "geometry.thickness",
    "geometry.a0",
    "cohesive.*",
    "effects.cohesive",
    "loading.rate",
    "loading.max_delta",
    "loading.steps",
    "supports.stiffness",
)


CASES: dict[str, CaseDefinition] = {
    "blocks": CaseDefinition(
        name="blocks",
        title="Rectangular blocks in contact (DDA teaching scene; block stacks and slopes)",
        keys=(*_COMMON, "geometry.blocks", "geometry.thickness", "contact.*",
              "effects.contact", "loading.gravity_x", "supports.stiffness"),
        defaults={
            "material.E": 1.0e4,
            "material.nu": 0.25,
            "material.density": 2.5e-3,
            "mesh.dx": 1.0,
            "mesh.dy": 1.0,
            "effects.contact": True,
            "effects.gravity": True,
            "contact.friction_angle": 30.0,
            "solver.dt": 0.5,
            "solver.t_end": 10.0,
            "solver.dynamic_ratio": 1.0,
        },
    ),
    "cantilever": CaseDefinition(
        name="cantilever",
        title="Cantilever with an end load against Timoshenko's solution (paper Sec. 7.1)",
        keys=(
            *_COMMON,
            "geometry.length",
            "geometry.height",
            "geometry.thickness",
            "loading.tip_load",
            "loading.distribution",
            "supports.*",
        ),
        defaults={
            "geometry.length": 30.0,
            "geometry.height": 1.0,
            "geometry.thickness": 1.0,
            "material.E": 3.0e5,
            "material.nu": 0.3,
            "mesh.dx": 0.25,
            "mesh.dy": 0.125,
        },
    ),
    "dcb": CaseDefinition(
        name="dcb",
        title="Double cantilever beam, mode I (paper Sec. 7.2)",
        keys=_FRACTURE,
        defaults={
            "geometry.length": 30.0,
            "geometry.half_height": 1.0,
            "geometry.thickness": 10.0,
            "geometry.a0": 9.0,
            "material.E": 1.26e5,
            "material.nu": 0.2,
            "mesh.dx": 0.25,
            "mesh.dy": 0.1,
            "cohesive.sigma_c": 70.0,
            "cohesive.tau_c": 200.0,
            "cohesive.G_Ic": 0.26,
            "cohesive.G_IIc": 1.002,
            "effects.cohesive": True,
            "loading.rate": 1.0e-3,
            "loading.max_delta": 1.5,
            "loading.steps": 150,
        },
    ),
    "enf": CaseDefinition(
        name="enf",
        title="End-notched flexure, mode II (paper Sec. 7.3)",
        keys=(*_FRACTURE, "contact.*", "effects.contact"),
        defaults={
            "geometry.length": 30.3,
            "geometry.half_height": 1.0,
            "geometry.thickness": 3.0,
            "geometry.a0": 9.0,
            "material.E": 7.0e4,
            "material.nu": 0.25,
            "mesh.dx": 0.3,
            "mesh.dy": 0.1,
            "cohesive.sigma_c": 70.0,
            # Table 1 (ENF: 200/220/240 MPa) and Fig. 18 use 220 MPa; the text of Sec. 7.3
            # sweeps 150/180/210 MPa. Table 1's middle value is the default.
            "cohesive.tau_c": 220.0,
            "cohesive.G_Ic": 0.26,
            "cohesive.G_IIc": 1.002,
            "effects.cohesive": True,
            "effects.contact": True,
            "contact.boundary": False,
            "loading.rate": 1.0e-3,
            "loading.max_delta": 1.2,
        },
    ),
    "mmb": CaseDefinition(
        name="mmb",
        title="Mixed-mode bending with its lever (paper Sec. 7.4)",
        keys=(*_FRACTURE, "geometry.lever_c", "contact.*", "effects.contact"),
        defaults={
            "geometry.length": 30.0,
            "geometry.half_height": 1.0,
            "geometry.thickness": 5.0,
            "geometry.a0": 9.0,
            "geometry.lever_c": 13.1,
            "material.E": 7.0e4,
            "material.nu": 0.25,
            "mesh.dx": 0.25,
            "mesh.dy": 0.1,
            "cohesive.sigma_c": 7.0,
            "cohesive.tau_c": 7.0,
            "cohesive.G_Ic": 1.002,
            "cohesive.G_IIc": 1.002,
            "effects.cohesive": True,
            "effects.contact": True,
            "contact.boundary": False,
            "loading.rate": 1.0e-3,
            # the analytical path reaches a mouth opening of 3 mm at a ≈ 17 mm (> L)
            "loading.max_delta": 3.0,
        },
    ),
}


@dataclass(frozen=True)
class Scene:
    """Everything one run needs, validated; nothing about the method.

    Build scenes with :func:`create_scene`; constructing one directly validates it too.
    """

    case: str
    geometry: Geometry = field(default_factory=Geometry)
    material: Material = field(default_factory=Material)
    mesh: MeshParams = field(default_factory=MeshParams)
    regions: Regions = field(default_factory=Regions)
    bonding: Bonding = field(default_factory=Bonding)
    cohesive: Cohesive = field(default_factory=Cohesive)
    contact: Contact = field(default_factory=Contact)
    loading: Loading = field(default_factory=Loading)
    supports: Supports = field(default_factory=Supports)
    effects: Effects = field(default_factory=Effects)
    solver: Solver = field(default_factory=Solver)
    output: Output = field(default_factory=Output)
    fem: FEMSettings = field(default_factory=FEMSettings)
    source: str = "built-in"
    base_dir: str = "."

    def __post_init__(self) -> None:
        if self.case not in CASES:
            raise SceneError(f"case = {self.case!r} is unknown{suggest(self.case, CASES)}; "
                             f"built-in cases: {', '.join(CASES)}")
        self._check_consistency()

    @property
    def definition(self) -> CaseDefinition:
        """The built-in case this scene is based on."""
        return CASES[self.case]

    def parameters(self) -> dict[str, Any]:
        """Every resolved parameter of the case, keyed by dotted name."""
        out: dict[str, Any] = {}
        for key in self.definition.all_keys():
            section, name = key.split(".", 1)
            value = getattr(getattr(self, section), name)
            out[key] = list(value) if isinstance(value, tuple) else value
        return out

    def replace(self, overrides: Mapping[str, Any]) -> Scene:
        """Return a new scene with dotted ``overrides`` applied (validated)."""
        return _apply(self.case, self._section_values(), overrides, self.source, self.base_dir)

    def mesh_file(self) -> Path:
        """Absolute path of ``mesh.file`` (relative paths are taken from the scene file)."""
        path = Path(self.mesh.file)
        return path if path.is_absolute() else Path(self.base_dir) / path

    def _section_values(self) -> dict[str, dict[str, Any]]:
        return {
            s.section: dataclasses.asdict(getattr(self, s.section)) for s in SECTIONS
        }

    def _check_consistency(self) -> None:
        """Checks across parameters, all before any mesh is built (issue #7)."""
        g, m = self.geometry, self.mesh
        if self.case == "cantilever":
            span, depth = g.length, g.height
        elif self.case == "blocks":
            boxes = _check_blocks(g.blocks)
            span = float(np.min(boxes[:, 2] - boxes[:, 0]))
            depth = float(np.min(boxes[:, 3] - boxes[:, 1]))
        else:
            span, depth = g.length, 2.0 * g.half_height
            if not g.a0 < g.length:
                raise SceneError(
                    f"geometry.a0 = {g.a0:g} must be shorter than geometry.length = "
                    f"{g.length:g} [mm]: allowed 0 ≤ a0 < {g.length:g}"
                )
        if m.fine_dx > 0.0 or m.fine_to > 0.0:
            self._check_band()
        if m.type != "file":
            if m.dx > span:
                raise SceneError(f"mesh.dx = {m.dx:g} is larger than the specimen length "
                                 f"{span:g} [mm]: allowed 0 < dx ≤ {span:g}")
            if m.dy > depth:
                raise SceneError(f"mesh.dy = {m.dy:g} is larger than the specimen depth "
                                 f"{depth:g} [mm]: allowed 0 < dy ≤ {depth:g}")
        elif not self.mesh.file:
            raise SceneError("mesh.type = 'file' needs mesh.file = path of a gmsh .msh file")
        elif not self.mesh_file().is_file():
            raise SceneError(f"mesh.file = {self.mesh.file!r}: no such file "
                             f"({self.mesh_file()})")
        else:
            self._check_file_regions()
        if self.effects.cohesive and self.case == "cantilever":
            raise SceneError("effects.cohesive is not available for the cantilever case")
        if self.effects.contact and self.case == "cantilever":
            raise SceneError(
                "effects.contact: the cantilever has no crack faces and one body; contact "
                "between bodies is the blocks case"
            )
        s = self.solver
        if self.effects.inertia and s.dt > s.t_end:
            raise SceneError(f"solver.dt = {s.dt:g} is larger than solver.t_end = {s.t_end:g}"
                             f" [ms]: allowed 0 < dt ≤ {s.t_end:g}")

    def _check_band(self) -> None:
        """``mesh.fine_dx`` / ``mesh.fine_to``: a band on a specimen's crack path."""
        g, m = self.geometry, self.mesh
        if self.case not in ("dcb", "enf", "mmb") or m.type == "file":
            raise SceneError(
                "mesh.fine_dx / mesh.fine_to: a crack-path band exists only on the built-in "
                "DCB, ENF and MMB meshes"
            )
        if not 0.0 < m.fine_dx <= m.dx:
            why = " (mesh.fine_to is set: the band needs a width)" if m.fine_dx == 0 else ""
            raise SceneError(f"mesh.fine_dx = {m.fine_dx:g} is out of range: allowed 0 < "
                             f"fine_dx ≤ mesh.dx = {m.dx:g} [mm]{why}")
        end = self.band_end()
        if not g.a0 < end <= g.length:
            raise SceneError(f"mesh.fine_to = {m.fine_to:g} must satisfy a0 = {g.a0:g} < "
                             f"fine_to ≤ geometry.length = {g.length:g} [mm]")

    def band_end(self) -> float:
        """Where the crack-path band ends [mm] (``mesh.fine_to``, 0 meaning the mid-span)."""
        return self.mesh.fine_to if self.mesh.fine_to > 0.0 else 0.5 * self.geometry.length

    def _check_file_regions(self) -> None:
        """User mesh: the tags named by ``regions.*`` exist, and D is not empty."""
        r = self.regions
        if self.effects.cohesive and r.fracture < 0 and r.fracture_facets < 0:
            raise SceneError(
                "effects.cohesive = true but the potential-fracture region is empty: set "
                "regions.fracture (cell tag of D) or regions.fracture_facets (facet tag of "
                "a crack path), allowed ≥ 0"
            )
        groups = msh_physical_groups(self.mesh_file())
        if groups is None:  # gmsh not importable here: the mesh reader checks later
            return
        wanted = [("fixed", 1, r.fixed), ("loaded", 1, r.loaded), ("continuum", 2, r.continuum),
                  ("fracture", 2, r.fracture), ("fracture_facets", 1, r.fracture_facets),
                  ("precrack", 1, r.precrack)]
        if self.case != "cantilever":
            wanted = wanted[2:]  # built-in specimens load points, not tagged boundaries
        for name, dim, tag in wanted:
            if tag >= 0 and (dim, tag) not in groups:
                kind = "facet" if dim == 1 else "cell"
                present = sorted(t for d, t in groups if d == dim)
                raise SceneError(
                    f"regions.{name} = {tag}: no {kind} physical group with this tag in "
                    f"mesh.file {self.mesh.file!r}; allowed: one of {present} or -1 (none)"
                )


def msh_physical_groups(path: Path) -> set[tuple[int, int]] | None:
    """The ``(dim, tag)`` physical groups of a gmsh file, read with gmsh without meshing.

    Returns None when gmsh cannot be imported, or is already initialized by the caller
    (its current model is left alone); the mesh reader then checks the tags itself.
    """
    try:
        import gmsh
    except ImportError:
        return None
    if gmsh.isInitialized():
        return None
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        return {(int(d), int(t)) for d, t in gmsh.model.getPhysicalGroups()}
    except Exception as err:  # gmsh raises a bare Exception on unreadable files
        raise SceneError(f"mesh.file = {str(path)!r} cannot be read by gmsh: {err}") from err
    finally:
        gmsh.finalize()


def _check_blocks(blocks: Sequence[Any]) -> Any:
    """``geometry.blocks`` as an ``(n, 4)`` array of [x0, y0, x1, y1], or a SceneError."""
    if not blocks:
        raise SceneError("geometry.blocks is empty: give at least one [x0, y0, x1, y1]")
    try:
        boxes = np.array([[float(v) for v in b] for b in blocks], dtype=np.float64)
    except (TypeError, ValueError):
        raise SceneError("geometry.blocks: every block is a list of four numbers "
                         "[x0, y0, x1, y1] in mm") from None
    if boxes.ndim != 2 or boxes.shape[1] != 4:
        raise SceneError("geometry.blocks: every block is a list of four numbers "
                         "[x0, y0, x1, y1] in mm")
    bad = np.flatnonzero((boxes[:, 2] <= boxes[:, 0]) | (boxes[:, 3] <= boxes[:, 1]))
    if bad.size:
        raise SceneError(f"geometry.blocks[{bad[0]}] = {boxes[bad[0]].tolist()}: needs "
                         "x1 > x0 and y1 > y0")
    return boxes


def parse_overrides(items: Sequence[str]) -> dict[str, Any]:
    """Parse ``KEY=VALUE`` strings; VALUE is read as a TOML value, else kept as a string.

    Example::

        parse_overrides(["material.E=7e4", "bonding.layout=vertex"])
        # {'material.E': 70000.0, 'bonding.layout': 'vertex'}
    """
    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise SceneError(f"--set {item!r}: expected KEY=VALUE, e.g. material.E=70000")
        text = text.strip()
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        out[key] = value
    return out


def _split_key(case: CaseDefinition, key: str) -> tuple[str, str]:
    section, dot, name = key.partition(".")
    if not dot or section not in _SECTION_BY_NAME:
        raise SceneError(
            f"unknown parameter {key!r}{suggest(key, case.all_keys())}; "
            f"'cdbbm cases' lists the parameters of {case.name}"
        )
    if name not in _SECTION_BY_NAME[section].field_names() or not case.accepts(key):
        raise SceneError(
            f"unknown parameter {key!r} for case {case.name}{suggest(key, case.all_keys())};"
            f" 'cdbbm cases' lists its parameters"
        )
    return section, name


def _apply(
    case_name: str,
    base: Mapping[str, Mapping[str, Any]],
    overrides: Mapping[str, Any],
    source: str,
    base_dir: str,
) -> Scene:
    case = CASES[case_name]
    where = "" if source == "built-in" else f"scene file {source}: "
    try:
        values = {s: dict(v) for s, v in base.items()}
        for key, value in overrides.items():
            section, name = _split_key(case, key)
            values[section][name] = value
        sections = {s.section: s(**values[s.section]) for s in SECTIONS}
        return Scene(case=case_name, source=source, base_dir=base_dir, **sections)
    except ParameterError as err:
        text = str(err)
        raise SceneError(text if text.startswith(where) else where + text) from err


def _case_defaults(case_name: str) -> dict[str, dict[str, Any]]:
    base = {s.section: dataclasses.asdict(s()) for s in SECTIONS}
    for key, value in CASES[case_name].defaults.items():
        section, name = key.split(".", 1)
        base[section][name] = value
    return base


def create_scene(
    case: str | Path,
    overrides: Mapping[str, Any] | Sequence[str] | None = None,
) -> Scene:
    """Build a validated scene from a built-in case name or a scene TOML file.

    Args:
        case: Built-in case name (``cdbbm cases``) or the path of a ``.toml`` scene file.
        overrides: Dotted ``{key: value}`` or ``["key=value", ...]`` applied last.

    Returns:
        The validated scene.

    Raises:
        SceneError: Unknown case or parameter, bad value or inconsistent scene; the message
            names the field and the allowed range.
    """
    if overrides is None:
        over: dict[str, Any] = {}
    elif isinstance(overrides, Mapping):
        over = dict(overrides)
    else:
        over = parse_overrides(list(overrides))
    text = str(case)
    if text.endswith(".toml") or Path(text).suffix == ".toml":
        case_name, file_over, base_dir = load_scene_file(Path(text))
        file_over.update(over)
        return _apply(case_name, _case_defaults(case_name), file_over, text, base_dir)
    if text not in CASES:
        raise SceneError(
            f"unknown case {text!r}{suggest(text, CASES)}: built-in cases are "
            f"{', '.join(CASES)}, or give a scene file ending in .toml"
        )
    return _apply(text, _case_defaults(text), over, "built-in", ".")


def load_scene_file(path: Path) -> tuple[str, dict[str, Any], str]:
    """Read a scene TOML file.

    The file names its base case and sets parameters by section::

        case = "cantilever"
        [material]
        E = 70000.0
        [mesh]
        type = "file"
        file = "beam.msh"   # relative to this file

    Returns:
        ``(case name, dotted overrides, folder of the file)``.

    Raises:
        SceneError: Missing file, TOML syntax error (with line and column), missing or
            unknown case, or a table/key that is not a parameter.
    """
    if not path.is_file():
        raise SceneError(f"scene file {str(path)!r} does not exist")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"scene file {path}: TOML syntax error: {err}") from err
    case_name = data.pop("case", None)
    if not isinstance(case_name, str):
        raise SceneError(f"scene file {path}: needs a top-level case = \"<name>\" "
                         f"(one of {', '.join(CASES)})")
    if case_name not in CASES:
        raise SceneError(f"scene file {path}: case = {case_name!r} is unknown"
                         f"{suggest(case_name, CASES)}")
    data.pop("name", None)
    over: dict[str, Any] = {}
    for section, table in data.items():
        if not isinstance(table, dict):
            raise SceneError(
                f"scene file {path}: top-level key {section!r} is not a parameter table"
                f"{suggest(section, _SECTION_BY_NAME)}"
            )
        for name, value in table.items():
            over[f"{section}.{name}"] = value
    return case_name, over, str(path.resolve().parent)
