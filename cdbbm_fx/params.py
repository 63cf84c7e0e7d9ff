# SPDX-License-Identifier: MIT
"""Validated parameter sections: the typed, unit-carrying building blocks of a scene.

Every section is a frozen dataclass whose fields carry their unit, a one-line description
and their allowed range in the field metadata. Validation runs in ``__post_init__``, so a
bad value fails when the section is built (from the CLI, a TOML file or the Python API),
before any mesh or solve. Units follow DESIGN.md §4: mm, N, MPa, ms, g.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from cdbbm_fx.laws.elastic import create_elastic_law

__all__ = [
    "Bonding",
    "Cohesive",
    "Contact",
    "Effects",
    "FEMSettings",
    "Geometry",
    "Loading",
    "Material",
    "MeshParams",
    "Output",
    "ParameterError",
    "ParameterWarning",
    "Regions",
    "SectionBase",
    "Solver",
    "Supports",
    "param",
    "suggest",
]


class ParameterError(ValueError):
    """A scene parameter is unknown, of the wrong type, or out of its allowed range."""


class ParameterWarning(UserWarning):
    """A parameter is valid but looks off (for example by a factor 1000 in its units)."""


def suggest(name: str, candidates: Iterable[str]) -> str:
    """Return a ``" (did you mean 'x'?)"`` hint for a misspelled ``name``, or ``""``."""
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def param(
    default: Any,
    unit: str,
    doc: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    choices: tuple[Any, ...] | None = None,
    typical: tuple[float, float] | None = None,
    row_length: int | None = None,
    doc_row: str = "",
) -> Any:
    """Declare a section field with its unit, description and allowed range.

    Args:
        default: Default value (its type is the field's type; lists become tuples).
        unit: Unit string, e.g. ``"MPa"``; ``"-"`` for dimensionless.
        doc: One-line description.
        low: Lower bound, or None.
        high: Upper bound, or None.
        low_open: Exclude ``low`` itself.
        high_open: Exclude ``high`` itself.
        choices: Allowed values for a string or enumerated field.
        typical: Range of ``|value|`` outside which a :class:`ParameterWarning` is issued
            (the units check: a value off by ~1000 was likely given in other units).
        row_length: List fields: every entry is a list of this many numbers.
        doc_row: List fields: what an entry holds, e.g. ``"[x, y, Fx, Fy]"``.
    """
    meta = {
        "unit": unit,
        "doc": doc,
        "low": low,
        "high": high,
        "low_open": low_open,
        "high_open": high_open,
        "choices": choices,
        "typical": typical,
        "row_length": row_length,
        "doc_row": doc_row,
    }
    if isinstance(default, list | tuple):
        return field(default=tuple(default), metadata=meta)
    return field(default=default, metadata=meta)


def _range_text(name: str, m: Mapping[str, Any]) -> str:
    lo, hi = m["low"], m["high"]
    parts = []
    if lo is not None:
        parts.append(f"{lo:g} {'<' if m['low_open'] else '≤'} ")
    parts.append(name)
    if hi is not None:
        parts.append(f" {'<' if m['high_open'] else '≤'} {hi:g}")
    return "".join(parts)


def _allowed(name: str, m: Mapping[str, Any]) -> str:
    """``", allowed 0 < E"`` for a bounded field, else ``""``."""
    if m.get("low") is None and m.get("high") is None:
        return ""
    return f", allowed {_range_text(name, m)}"


#: Unit slips the units check names: (factor, what the value was probably given in).
_UNIT_SLIPS: dict[str, tuple[tuple[float, str], ...]] = {
    "MPa": ((1e-3, "GPa"), (1e6, "Pa"), (1e3, "kPa")),
    "mm": ((1e-3, "m"), (1e-1, "cm")),
    "N/mm": ((1e3, "N/m = J/m^2"),),
    "g/mm^3": ((1e6, "kg/m^3"), (1e3, "g/cm^3")),
    "mm/ms^2": ((1e3, "m/s^2"),),
    "N/mm^3": ((1e9, "N/m^3"),),
}


def _units_hint(key: str, value: float, unit: str, typical: tuple[float, float]) -> str:
    """Message of the units check, naming the likely unit slip when one fits."""
    text = (f"{key} = {value:g} {unit} is outside the usual {typical[0]:g}–{typical[1]:g} "
            f"{unit}: check the units (mm, N, MPa, ms, g)")
    for factor, other in _UNIT_SLIPS.get(unit, ()):
        if typical[0] <= abs(value) / factor <= typical[1]:
            return text + f"; was it given in {other}? That is {value / factor:g} {unit}"
    return text


@dataclass(frozen=True)
class SectionBase:
    """Base of all parameter sections: type coercion and range checks in ``__post_init__``."""

    section: ClassVar[str] = ""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            checked = self._check(f, value)
            if checked is not value:
                object.__setattr__(self, f.name, checked)

    def _check(self, f: dataclasses.Field[Any], value: Any) -> Any:
        key = f"{self.section}.{f.name}"
        m = f.metadata
        default = f.default
        unit = m.get("unit", "-")
        if isinstance(default, bool):
            if not isinstance(value, bool):
                raise ParameterError(f"{key} = {value!r} must be true or false")
            return value
        if isinstance(default, int | float) and not isinstance(default, bool):
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ParameterError(f"{key} = {value!r} must be a number [{unit}]"
                                     f"{_allowed(f.name, m)}")
            if isinstance(default, int) and not isinstance(default, bool):
                if not math.isfinite(value) or float(value) != int(value):
                    raise ParameterError(f"{key} = {value!r} must be a whole number"
                                         f"{_allowed(f.name, m)}")
                value = int(value)
            else:
                value = float(value)
            if not math.isfinite(value):
                raise ParameterError(f"{key} = {value!r} must be finite [{unit}]"
                                     f"{_allowed(f.name, m)}")
            lo, hi = m.get("low"), m.get("high")
            bad_lo = lo is not None and (value < lo or (m["low_open"] and value == lo))
            bad_hi = hi is not None and (value > hi or (m["high_open"] and value == hi))
            if bad_lo or bad_hi:
                raise ParameterError(
                    f"{key} = {value:g} is out of range: allowed {_range_text(f.name, m)}"
                    f" [{unit}]"
                )
            typical = m.get("typical")
            if typical is not None and value != 0 and not (typical[0] <= abs(value) <= typical[1]):
                warnings.warn(_units_hint(key, value, unit, typical), ParameterWarning,
                              stacklevel=4)
            return value
        if isinstance(default, str):
            if not isinstance(value, str):
                raise ParameterError(f"{key} = {value!r} must be a string")
            choices = m.get("choices")
            if choices is not None and value not in choices:
                raise ParameterError(
                    f"{key} = {value!r} is not allowed: choose one of {', '.join(choices)}"
                    f"{suggest(value, choices)}"
                )
            return value
        if isinstance(default, tuple):
            if isinstance(value, str) or not isinstance(value, list | tuple):
                raise ParameterError(f"{key} = {value!r} must be a list")
            out = tuple(tuple(v) if isinstance(v, list) else v for v in value)
            width = m.get("row_length")
            if width is not None:
                for row in out:
                    ok = isinstance(row, tuple) and len(row) == width and all(
                        isinstance(v, int | float) and not isinstance(v, bool)
                        and math.isfinite(v) for v in row
                    )
                    if not ok:
                        raise ParameterError(
                            f"{key}: entry {list(row) if isinstance(row, tuple) else row!r} "
                            f"must be a list of {width} finite numbers {m['doc_row']}"
                        )
            return out
        return value

    @classmethod
    def field_names(cls) -> list[str]:
        """Names of the section's fields."""
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def describe(cls) -> dict[str, dict[str, Any]]:
        """Unit, description, default and range of every field, keyed by dotted name."""
        out: dict[str, dict[str, Any]] = {}
        for f in dataclasses.fields(cls):
            m = f.metadata
            info: dict[str, Any] = {"default": f.default, "unit": m["unit"], "doc": m["doc"]}
            if m["choices"]:
                info["choices"] = list(m["choices"])
            if m["low"] is not None or m["high"] is not None:
                info["range"] = _range_text(f.name, m)
            out[f"{cls.section}.{f.name}"] = info
        return out


@dataclass(frozen=True)
class Geometry(SectionBase):
    """Specimen geometry [mm]."""

    section: ClassVar[str] = "geometry"
    length: float = param(
        30.0, "mm", "specimen length (cantilever: L; DCB/ENF/MMB: total length 2L)",
        low=0, low_open=True, typical=(0.5, 1e5),
    )
    height: float = param(
        1.0, "mm", "beam depth (cantilever: h; TPB: H)", low=0, low_open=True,
        typical=(0.05, 1e4),
    )
    half_height: float = param(
        1.0, "mm", "arm thickness h, half the specimen height (DCB/ENF/MMB)",
        low=0, low_open=True, typical=(0.05, 1e4),
    )
    thickness: float = param(
        1.0, "mm", "out-of-plane thickness B", low=0, low_open=True, typical=(0.05, 1e5)
    )
    a0: float = param(9.0, "mm", "pre-crack length a0 (TPB: the notch depth)", low=0,
                      typical=(0.05, 1e5))
    span: float = param(
        2000.0, "mm", "TPB: span S between the supports (the beam's length)", low=0,
        low_open=True, typical=(0.5, 1e5),
    )
    lever_c: float = param(
        13.1, "mm", "MMB lever length c", low=0, low_open=True, typical=(0.05, 1e5)
    )
    blocks: tuple[Any, ...] = param(
        ((0.0, 0.0, 10.0, 2.0), (3.0, 2.0, 7.0, 4.0)), "mm",
        "blocks case: rectangles [x0, y0, x1, y1], each meshed into sub-blocks and bonded "
        "inside; separate blocks meet only through contact; the lowest block's bottom is fixed",
    )


@dataclass(frozen=True)
class Material(SectionBase):
    """Linear elastic bulk material: isotropic, or an orthotropic ply in the x, y, z axes.

    ``model = orthotropic`` reads E1, E2, G12, nu12 (axis 1 = x along the beam, 2 = y
    through the thickness, 3 = z the width) and, in plane strain, E3, nu13, nu23
    (cdbbm_fx.laws.elastic); E and nu are then unused. The compliance is checked positive
    definite here, before any mesh.
    """

    section: ClassVar[str] = "material"
    model: str = param(
        "isotropic", "-", "isotropic (E, nu) or orthotropic (E1, E2, G12, nu12; in plane "
        "strain also E3, nu13, nu23)", choices=("isotropic", "orthotropic"),
    )
    E: float = param(
        3.0e5, "MPa", "Young's modulus", low=0, low_open=True, typical=(500.0, 1.5e6)
    )
    nu: float = param(0.3, "-", "Poisson's ratio", low=0.0, high=0.5, high_open=True)
    E1: float = param(
        1.353e5, "MPa", "orthotropic: modulus along x (the fibre)", low=0, low_open=True,
        typical=(500.0, 1.5e6),
    )
    E2: float = param(
        9.0e3, "MPa", "orthotropic: modulus along y (through the thickness)", low=0,
        low_open=True, typical=(100.0, 1.5e6),
    )
    G12: float = param(
        5.2e3, "MPa", "orthotropic: in-plane shear modulus", low=0, low_open=True,
        typical=(50.0, 1.0e6),
    )
    nu12: float = param(
        0.24, "-", "orthotropic: Poisson's ratio nu12 (contraction in y under a stress in x; "
        "nu21 = nu12·E2/E1)", low=-1.0, low_open=True,
    )
    E3: float = param(
        0.0, "MPa", "orthotropic, plane strain: modulus along z (0: E2, transversely "
        "isotropic)", low=0.0, typical=(100.0, 1.5e6),
    )
    nu13: float = param(
        -1.0, "-", "orthotropic, plane strain: Poisson's ratio nu13 (-1: nu12, transversely "
        "isotropic)", low=-1.0,
    )
    nu23: float = param(
        0.46, "-", "orthotropic, plane strain: Poisson's ratio nu23 (transverse; 0.46 for "
        "carbon/epoxy)", low=-1.0, low_open=True,
    )
    density: float = param(
        7.8e-3, "g/mm^3", "mass density (7.8e-3 g/mm^3 = 7800 kg/m^3)", low=0,
        low_open=True, typical=(1e-5, 3e-2),
    )
    plane: str = param("stress", "-", "2D idealisation", choices=("stress", "strain"))

    #: The constants only the orthotropic model reads.
    PLY_CONSTANTS: ClassVar[tuple[str, ...]] = ("E1", "E2", "G12", "nu12", "E3", "nu13",
                                                "nu23")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.model == "isotropic":
            for f in dataclasses.fields(self):
                if f.name in self.PLY_CONSTANTS and getattr(self, f.name) != f.default:
                    raise ParameterError(
                        f"material.{f.name} = {getattr(self, f.name):g} is a constant of the "
                        "orthotropic model: set material.model = orthotropic (E and nu are "
                        "the isotropic model's)")
        try:
            create_elastic_law(self).check()
        except ValueError as err:
            raise ParameterError(str(err)) from None


@dataclass(frozen=True)
class MeshParams(SectionBase):
    """Sub-block (or element) mesh."""

    section: ClassVar[str] = "mesh"
    type: str = param(
        "rect", "-",
        "rect: rectangles; skew: parallelograms slanted alternately row by row "
        "(herringbone); triangle: "
        "rectangles cut by a diagonal; file: a gmsh .msh given by mesh.file",
        choices=("rect", "skew", "triangle", "file"),
    )
    dx: float = param(0.25, "mm", "sub-block width", low=0, low_open=True, typical=(1e-3, 1e4))
    dy: float = param(
        0.125, "mm", "sub-block height", low=0, low_open=True, typical=(1e-3, 1e4)
    )
    file: str = param("", "-", "path of a gmsh .msh file (mesh.type = file)")
    fine_dx: float = param(
        0.0, "mm", "fracture specimens: column width in a band on the crack path (DCB, "
        "ENF, MMB: from a0 to mesh.fine_to; TPB: around the ligament); 0: no band",
        low=0.0, typical=(1e-3, 1e4),
    )
    fine_to: float = param(
        0.0, "mm", "DCB, ENF, MMB: where the mesh.fine_dx band ends (0: the mid-span L); "
        "TPB: the band's half-width (0: one beam depth)", low=0.0,
    )
    distortion: float = param(
        0.0, "-", "random perturbation of interior nodes, as a fraction of the cell size",
        low=0.0, high=0.4,
    )
    seed: int = param(0, "-", "random seed of mesh.distortion", low=0)


@dataclass(frozen=True)
class Regions(SectionBase):
    """Physical-group tags of a user mesh (mesh.type = file); -1 means 'not present'."""

    section: ClassVar[str] = "regions"
    fixed: int = param(1, "-", "facet tag of the supported (clamped) boundary", low=-1)
    loaded: int = param(2, "-", "facet tag of the loaded boundary", low=-1)
    continuum: int = param(-1, "-", "cell tag of the continuum region C (-1: all cells)", low=-1)
    fracture: int = param(
        -1, "-", "cell tag of the potential-fracture region D (every interface inside it is "
        "cohesive)", low=-1,
    )
    fracture_facets: int = param(
        -1, "-", "facet tag of potential-fracture interfaces (a crack path), -1: none", low=-1
    )
    precrack: int = param(-1, "-", "facet tag of pre-cracked interfaces (no spring)", low=-1)


@dataclass(frozen=True)
class Bonding(SectionBase):
    """Bonding springs between sub-blocks of the continuum region (paper Sec. 3, module 1)."""

    section: ClassVar[str] = "bonding"
    layout: str = param(
        "edge", "-",
        "edge: one spring per shared edge at its midpoint plus weak vertex springs (default, "
        "does not lock); vertex: one spring at each shared vertex pair (the paper's layout, "
        "locks in bending on quadrilaterals)",
        choices=("edge", "vertex"),
    )
    stiffness: float = param(
        1000.0, "-", "normal spring stiffness k_n as a multiple of E·B (paper: 100–200; "
        "1000 by default, see docs/bonding_layout.md)",
        low=0, low_open=True,
    )
    shear_ratio: float = param(
        1.0, "-", "r = k_n / k_s, normal over shear stiffness (paper: width/height ratio)",
        low=0, low_open=True,
    )
    vertex_stiffness: float = param(
        1.0e-3, "-", "edge layout: stiffness of the weak vertex springs as a multiple of E·B "
        "(absolute, so that it does not grow with bonding.stiffness)",
        low=0.0,
    )


@dataclass(frozen=True)
class Cohesive(SectionBase):
    """Cohesive springs of the potential-fracture region (paper Secs. 4–5)."""

    section: ClassVar[str] = "cohesive"
    sigma_c: float = param(
        70.0, "MPa", "normal cohesive strength σc", low=0, low_open=True, typical=(0.1, 1e4)
    )
    tau_c: float = param(
        200.0, "MPa", "shear cohesive strength τc", low=0, low_open=True, typical=(0.1, 1e4)
    )
    G_Ic: float = param(
        0.26, "N/mm", "mode-I fracture energy", low=0, low_open=True, typical=(1e-3, 100.0)
    )
    G_IIc: float = param(
        1.002, "N/mm", "mode-II fracture energy", low=0, low_open=True, typical=(1e-3, 100.0)
    )
    criterion: str = param(
        "quadratic", "-", "mixed-mode failure criterion: quadratic or linear (power law, "
        "Eq. 35, power 2 or 1), or bk (Benzeggagh–Kenane: G_c = G_Ic + (G_IIc − G_Ic)·"
        "(G_II/G_T)^bk_eta)", choices=("quadratic", "linear", "bk"),
    )
    bk_eta: float = param(
        2.0, "-", "exponent η of the Benzeggagh–Kenane criterion (cohesive.criterion = bk)",
        low=0, low_open=True, typical=(0.1, 20.0),
    )
    mixed_mode: str = param(
        "criterion", "-", "criterion: the paper's independent laws per mode, a spring removed "
        "when the criterion is met; coupled: one damage variable whose tractions reach zero "
        "at the criterion's mixed-mode final opening (cdbbm_fx.laws.coupled)",
        choices=("criterion", "coupled"),
    )
    mode_mix: str = param(
        "traction", "-", "mode mix of the coupled law with BK (Abaqus' MODE MIX RATIO): "
        "traction, the final opening from the current openings' mixity; energy, a spring "
        "fails when it has dissipated G_c of its own dissipation ratio G_II/G_T "
        "(cdbbm_fx.laws.energy_mix)", choices=("traction", "energy"),
    )
    layout: str = param(
        "midpoint", "-", "cohesive springs per interface: midpoint (one, tributary length = "
        "edge) or vertex (the paper's Fig. 3: one at each end, half the edge each)",
        choices=("midpoint", "vertex"),
    )
    normal_stiffness: float = param(
        0.0, "N/mm^3", "initial normal stiffness per area K_n0; 0: Eq. 32, E / dy (a ply: the "
        "modulus normal to the crack, E2 for the beams)", low=0.0,
        typical=(1.0, 1e11),
    )
    shear_stiffness: float = param(
        0.0, "N/mm^3", "initial shear stiffness per area K_s0; 0: Eq. 32, G / dy (a ply: "
        "G12 / dy)", low=0.0,
        typical=(1.0, 1e11),
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        eta = next(f for f in dataclasses.fields(self) if f.name == "bk_eta")
        if self.criterion != "bk" and self.bk_eta != eta.default:
            raise ParameterError(f"cohesive.bk_eta = {self.bk_eta:g} is the exponent of the "
                                 "Benzeggagh–Kenane criterion: set cohesive.criterion = bk")
        if self.mode_mix == "energy" and (self.criterion != "bk"
                                          or self.mixed_mode != "coupled"):
            raise ParameterError(
                "cohesive.mode_mix = energy is the coupled BK law's: set cohesive.criterion "
                f"= bk (now {self.criterion}) and cohesive.mixed_mode = coupled (now "
                f"{self.mixed_mode})")


@dataclass(frozen=True)
class Contact(SectionBase):
    """DDA contact on boundaries and crack faces (paper Sec. 6, modules 2–3)."""

    section: ClassVar[str] = "contact"
    stiffness: float = param(
        1.0, "-", "normal penalty per contact as a multiple of E·B (paper Sec. 6: about E)",
        low=0, low_open=True,
    )
    shear_ratio: float = param(
        1.0, "-", "shear penalty of a locked contact over the normal penalty", low=0,
        low_open=True,
    )
    friction_angle: float = param(0.0, "deg", "Coulomb friction angle", low=0, high=89)
    cohesion: float = param(0.0, "MPa", "contact cohesion (shear held at zero normal force)",
                            low=0)
    search_distance: float = param(
        0.0, "mm", "largest gap still detected as a contact (0: a quarter of the smallest "
        "sub-block height)", low=0,
    )
    penetration_tolerance: float = param(
        1.0e-3, "-", "largest accepted penetration as a fraction of the smallest sub-block "
        "height (deeper: the penalty is raised, up to 4 times per step)", low=0,
        low_open=True, high=1,
    )
    max_open_close: int = param(
        20, "-", "open–close iterations per step before the step is cut", low=1
    )
    boundary: bool = param(
        True, "-", "whether the outer boundary takes part in contact (crack faces always do)"
    )


@dataclass(frozen=True)
class Loading(SectionBase):
    """Loads and load control."""

    section: ClassVar[str] = "loading"
    tip_load: float = param(
        -1.0, "N", "cantilever end load P in y (total over B; negative is downward)"
    )
    distribution: str = param(
        "parabolic", "-",
        "cantilever end load: parabolic shear traction (Timoshenko) or uniform traction",
        choices=("parabolic", "uniform"),
    )
    ramp_time: float = param(
        0.0, "ms", "dynamic runs: time over which loads ramp linearly to full value", low=0
    )
    gravity: float = param(
        -9.81e-3, "mm/ms^2", "gravity in y, applied when effects.gravity is on (-9.81e-3)",
        typical=(1e-4, 1.0),
    )
    gravity_x: float = param(
        0.0, "mm/ms^2", "gravity in x (with loading.gravity: a tilted gravity, e.g. a slope)"
    )
    point_loads: tuple[Any, ...] = param(
        (), "N", "extra point loads as a list of [x, y, Fx, Fy] (x, y in mm; F in N)",
        row_length=4, doc_row="[x, y, Fx, Fy] (mm, mm, N, N)",
    )
    rate: float = param(1.0e-3, "mm/ms", "displacement loading rate", low=0, low_open=True)
    max_delta: float = param(1.5, "mm", "final load-point quantity Δ", low=0, low_open=True)
    steps: int = param(
        300, "-", "fracture runs: number of equal steps of the prescribed displacement "
        "(with inertia: the base time steps, Δt = max_delta / (rate · steps), halved at crack "
        "jumps)", low=1,
    )


@dataclass(frozen=True)
class Supports(SectionBase):
    """Supports as DDA fixed points (penalty springs to the ground)."""

    section: ClassVar[str] = "supports"
    type: str = param(
        "clamped", "-",
        "cantilever root: clamped (all root points fixed) or timoshenko (the exact solution's "
        "root displacements prescribed)",
        choices=("clamped", "timoshenko"),
    )
    stiffness: float = param(
        1000.0, "-", "fixed-point penalty stiffness as a multiple of E·B", low=0, low_open=True
    )


@dataclass(frozen=True)
class Effects(SectionBase):
    """The physical effects the scene calls for; terms whose effect is off are never built."""

    section: ClassVar[str] = "effects"
    inertia: bool = param(False, "-", "mass matrix and DDA dynamic time stepping (Eq. 8)")
    gravity: bool = param(False, "-", "body force ρ·g")
    cohesive: bool = param(False, "-", "cohesive springs in the potential-fracture region")
    contact: bool = param(False, "-", "contact on boundaries and crack faces")


@dataclass(frozen=True)
class Solver(SectionBase):
    """Time stepping and linear algebra."""

    section: ClassVar[str] = "solver"
    dt: float = param(0.05, "ms", "time step Δt of the DDA implicit step", low=0, low_open=True)
    t_end: float = param(20.0, "ms", "end time of a dynamic run", low=0, low_open=True)
    dynamic_ratio: float = param(
        0.95, "-", "fraction of the velocity carried to the next step (1: fully dynamic; "
        "< 1: damped, quasi-static DDA)", low=0.0, high=1.0,
    )
    lu_package: str = param(
        "mumps", "-", "PETSc direct solver package",
        choices=("mumps", "superlu_dist", "petsc"),
    )
    petsc_prefix: str = param("cdbbm_", "-", "PETSc options prefix of the linear solver")
    nonlinear: str = param(
        "newton", "-", "quasi-static crack growth: newton (consistent tangent, line search, "
        "falls back to the secant iteration when it fails) or secant (monotone secant only)",
        choices=("newton", "secant"),
    )
    snap_back: str = param(
        "trace", "-", "quasi-static crack growth, where Newton fails (a snap-back): trace "
        "(follow the path with the opening of the spring nearest to failure as the control, "
        "then the secant iteration if that fails) or relax (the secant iteration only)",
        choices=("trace", "relax"),
    )
    max_iterations: int = param(
        40, "-", "quasi-static crack growth: iterations per step before a step cut", low=1
    )
    tolerance: float = param(
        1.0e-6, "-", "secant iteration (and Newton's fallback): converged when no spring's "
        "secant stiffness changes by more than this fraction of its initial value",
        low=0, low_open=True, high=0.1,
    )
    max_cuts: int = param(
        8, "-", "step halvings allowed per step before the run stops (dynamic crack growth: "
        "halvings of the base step; at the last one the secant fallback may relax a jump)",
        low=0,
    )


@dataclass(frozen=True)
class Output(SectionBase):
    """What a run writes besides history.csv and summary.json."""

    section: ClassVar[str] = "output"
    fields: bool = param(
        False, "-", "write sub-block unknowns, stresses, displacements (and the cohesive "
        "damage per sub-block) to fields.xdmf"
    )
    every: int = param(1, "-", "write a history row every N accepted steps", low=1)
    deflection_points: int = param(
        121, "-", "cantilever: number of mid-plane points in deflection.csv", low=2
    )
    checkpoint_every: int = param(
        10, "-", "write a restart checkpoint (checkpoint.*.npz) every N accepted steps, for "
        "cdbbm run --resume DIR; 0: never", low=0,
    )


@dataclass(frozen=True)
class FEMSettings(SectionBase):
    """Settings of the finite-element reference (``--method fem``, reference_fem/)."""

    section: ClassVar[str] = "fem"
    element: str = param(
        "Q2", "-", "element: Q1/Q2 on quadrilaterals, P1/P2 on triangles",
        choices=("Q1", "Q2", "P1", "P2"),
    )
    control: str = param(
        "arc_length", "-", "load control: arc_length (path-following) or displacement",
        choices=("arc_length", "displacement"),
    )
    steps: int = param(150, "-", "target number of load or arc-length steps", low=1)
    max_iterations: int = param(25, "-", "Newton iterations per step before a cut", low=1)
    tolerance: float = param(
        1.0e-8, "-", "relative residual tolerance of Newton", low=0, low_open=True, high=1e-2
    )
    max_cuts: int = param(12, "-", "step cuts allowed per step before the run stops", low=0)
    interface_stiffness: float = param(
        0.0, "N/mm^3", "initial cohesive stiffness per area K0; 0 means Eq. 32 (E / dy; a "
        "ply: the modulus normal to the crack)",
        low=0.0, typical=(1.0, 1e11),
    )


SECTIONS: tuple[type[SectionBase], ...] = (
    Geometry,
    Material,
    MeshParams,
    Regions,
    Bonding,
    Cohesive,
    Contact,
    Loading,
    Supports,
    Effects,
    Solver,
    Output,
    FEMSettings,
)
