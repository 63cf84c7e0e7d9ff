# SPDX-License-Identifier: MIT
r"""The orthotropic cantilever (issue #15): both methods against Lekhnitskii's solution.

The ply of Alfano & Crisfield (E1 = 135.3 GPa, E2 = 9.0 GPa, G12 = 5.2 GPa, ν12 = 0.24,
the ``material.*`` defaults of ``material.model = orthotropic``, plane stress) on the
cantilever's geometry (L = 30 mm, h = 1 mm, B = 1 mm, P = 1 N as parabolic end shear).
The reference is Lekhnitskii's tip deflection
(:func:`cdbbm_fx.specimens.cantilever.lekhnitskii_tip_deflection`); with E1/G12 = 26 its
shear term is 0.73 % of it (0.22 % for the isotropic beam), so a law that loses G12 is seen.

Each layout that does not lock (the CDBBM's rectangles and skewed quadrilaterals with edge
springs, the FE reference's Q2 and Q1) is run at every level of a refinement sweep
(dy = dx/2) twice:

* **clamped** root (``supports.type = clamped``, the default scene): the issue's check,
  the tip within 1 % of Lekhnitskii at the default mesh (dx = 0.25 mm, 120 × 8 cells).
  A fully clamped root is not Lekhnitskii's root condition (u = 0 and a horizontal
  mid-plane at the root centre, so the root section turns by the shear angle
  :math:`s_{66}\tau`); the clamped beam's own limit, estimated by the FE Q2 run at the
  finest level, differs from Lekhnitskii by the *root offset* (+0.13 % for this ply), so
  clamped errors do not go to zero. Their distance to that limit is the second error.
* **exact root** (``supports.type = timoshenko``: Lekhnitskii's displacements prescribed
  on x = 0): the problem whose solution is Lekhnitskii's, so its error measures the
  discretisation alone. *Converging* is judged on it: the error's magnitude decreases from
  level to level until it reaches the run's round-off (:data:`ROUND_OFF_FACTOR` times its energy
  residual ``|W − U|/W``, the solve's relative error in the displacement work-conjugate to
  the end load, which is nearly the tip's).

Cost is each run's CPU time in this process (:func:`verification.cantilever.run_cantilever`).

Measured (dx = 0.5, 0.25, 0.125, 0.0625, 0.03125 mm; exact root): CDBBM rectangles +1.37,
−0.82, −0.65, −0.24, −0.018 %; skewed quadrilaterals +1.59, −0.37, −0.16, +0.25, +0.46 %
(not converging below 0.125 mm: a constant +0.48 % over the rectangles, the bonding
springs' compliance on the 45° edges, E(45°) = E1/10.4; 10 × stiffer springs converge,
−0.010 % at 0.03125 mm; 100 × stiffer reach the solve's conditioning there; see
docs/laminates.md; isotropic skewed quadrilaterals converge); FE Q2 −2.8e-7,
−2.8e-8, then round-off; FE Q1 −0.98, −0.25, −0.06, −0.015, −0.004 %. Clamped, at the
default mesh: −0.69, −0.25, +0.133, −0.125 %; root offset +0.133 %.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from cdbbm_fx.scene import create_scene
from cdbbm_fx.specimens.cantilever import lekhnitskii_displacement

from .analytic_ply import orthotropic_tip_deflection
from .cantilever import Variant, observed_rate, refinement_levels, run_cantilever, warm_up

__all__ = ["DEFAULT_DX", "LAYOUTS", "LIMIT_LAYOUT", "PLY", "ROUND_OFF_FACTOR", "TOLERANCE",
           "converging", "first_rise", "round_off", "run_ply_cantilever_study"]

#: The ply (the orthotropic model's defaults, plane stress).
PLY: dict[str, Any] = {"material.model": "orthotropic"}

#: The layouts that do not lock, both methods.
LAYOUTS: dict[str, Variant] = {
    "rect-edge": Variant("CDBBM, rectangles, edge springs (default)", {}),
    "skew-edge": Variant("CDBBM, skewed quadrilaterals, edge springs", {"mesh.type": "skew"}),
    "fem-Q2": Variant("FE reference, Q2 (default)", {"fem.element": "Q2"}, "fem"),
    "fem-Q1": Variant("FE reference, Q1", {"fem.element": "Q1"}, "fem"),
}

#: The layout whose finest clamped run estimates the clamped beam's limit.
LIMIT_LAYOUT = "fem-Q2"
#: The issue's tolerance on the tip at the default mesh.
TOLERANCE = 0.01
#: The default mesh width dx [mm] (120 × 8 cells).
DEFAULT_DX = 0.25
#: A run's round-off, relative to its tip, is this times its energy residual
#: ``|W − U|/W``
#: (measured up to 4e-7 for the FE's finest slender beams, 1e-10 on coarse ones).
ROUND_OFF_FACTOR = 10.0


def round_off(run: dict[str, Any]) -> float:
    """The relative tip error a run cannot resolve (:data:`ROUND_OFF_FACTOR` × residual)."""
    return ROUND_OFF_FACTOR * float(run["energy_residual"])


def converging(errors: Sequence[float], floors: Sequence[float]) -> bool:
    """Whether the error's magnitude falls at each level, or is at that level's ``floors``."""
    mags = [abs(e) for e in errors]
    return all(b < a or b <= f
               for a, b, f in zip(mags, mags[1:], floors[1:], strict=False))


def first_rise(h: Sequence[float], errors: Sequence[float], floors: Sequence[float]
               ) -> float | None:
    """The first width h where the error's magnitude rose (and is not at round-off), or None."""
    for k in range(1, len(errors)):
        if abs(errors[k]) >= abs(errors[k - 1]) and abs(errors[k]) > floors[k]:
            return float(h[k])
    return None


def run_ply_cantilever_study(
    *, quick: bool, progress: Callable[[str], None] = print,
    levels: Sequence[float] | None = None,
) -> dict[str, Any]:
    """Run the orthotropic cantilever with both methods; every number of its section.

    Args:
        quick: The quick profile's three levels (dx = 0.5, 0.25, 0.125 mm).
        progress: Where per-run progress lines go.
        levels: Widths dx [mm] instead of the profile's (must hold :data:`DEFAULT_DX`).

    Returns:
        ``material``, ``exact`` (Lekhnitskii's tip and mid-plane line), ``root_offset``
        (the clamped limit over Lekhnitskii − 1), ``layouts`` (per layout: label,
        method, rows per level with both errors and the CPU times, the default-mesh
        row, the observed order and the verdicts) and ``study_wall_time_s``.
    """
    widths = tuple(levels) if levels is not None else refinement_levels(quick)
    if DEFAULT_DX not in widths:
        raise ValueError(f"levels {widths} must hold the default dx = {DEFAULT_DX} mm")
    scene = create_scene("cantilever", PLY)
    g, P = scene.geometry, scene.loading.tip_load
    from cdbbm_fx.laws.elastic import create_elastic_law

    law = create_elastic_law(scene.material)
    s = law.plane_compliance()
    comp = {"s11": float(s[0, 0]), "s12": float(s[0, 1]), "s66": float(s[2, 2])}
    exact = orthotropic_tip_deflection(law, P=P, L=g.length, h=g.height, B=g.thickness)
    shear = (2 * comp["s66"] - comp["s12"]) * g.height**2 / (8 * comp["s11"] * g.length**2)
    x = np.linspace(0.0, g.length, 121)
    line = lekhnitskii_displacement(x, 0.0, P=P, L=g.length, h=g.height, B=g.thickness,
                                    **comp)[1]
    warm_up(PLY)
    t0 = time.perf_counter()
    raw: dict[str, list[dict[str, Any]]] = {}
    for name, v in LAYOUTS.items():
        rows: list[dict[str, Any]] = []
        for h in widths:
            over = {**PLY, **v.overrides, "mesh.dx": h, "mesh.dy": 0.5 * h}
            fixed = run_cantilever(name, over, v.method)
            root = run_cantilever(name, {**over, "supports.type": "timoshenko"}, v.method)
            rows.append({"h": h, "cells": fixed.cells,
                         "clamped": fixed.as_dict(), "exact_root": root.as_dict(),
                         "deflection": fixed.deflection if h == DEFAULT_DX else None})
            progress(f"  ply cantilever {name:<10} dx={h:<7g} clamped "
                     f"{100 * fixed.relative_error:+8.3f} %, exact root "
                     f"{100 * root.relative_error:+9.4f} %  "
                     f"{fixed.cpu_time_s + root.cpu_time_s:6.2f} s CPU")
        raw[name] = rows
    limit = raw[LIMIT_LAYOUT][-1]["clamped"]["tip_deflection"]  # the clamped beam
    layouts: dict[str, Any] = {}
    for name, rows in raw.items():
        for r in rows:
            r["clamped"]["limit_error"] = r["clamped"]["tip_deflection"] / limit - 1.0
        default = next(r for r in rows if r["h"] == DEFAULT_DX)
        exact_errors = [r["exact_root"]["relative_error"] for r in rows]
        floors = [round_off(r["exact_root"]) for r in rows]
        for r in rows:
            r["exact_root"]["at_round_off"] = (abs(r["exact_root"]["relative_error"])
                                               <= round_off(r["exact_root"]))
        above = [(r["h"], e) for r, e, f in zip(rows, exact_errors, floors, strict=True)
                 if abs(e) > f]
        clamped = rows[:-1] if name == LIMIT_LAYOUT else rows  # its finest is the limit
        layouts[name] = {
            "label": LAYOUTS[name].label, "method": LAYOUTS[name].method, "rows": rows,
            "default": default,
            "within_tolerance": abs(default["clamped"]["relative_error"]) < TOLERANCE,
            "exact_root_within_tolerance":
                abs(default["exact_root"]["relative_error"]) < TOLERANCE,
            "converging": converging(exact_errors, floors),
            "first_rise": first_rise([r["h"] for r in rows], exact_errors, floors),
            "converging_to_clamped_limit": converging(
                [r["clamped"]["limit_error"] for r in clamped],
                [round_off(r["clamped"]) for r in clamped]),
            "observed_rate": observed_rate([h for h, _ in above], [e for _, e in above]),
        }
    return {
        "material": {k: getattr(scene.material, k) for k in ("E1", "E2", "G12", "nu12",
                                                              "plane")},
        "exact": {"tip_deflection": exact, "shear_share": shear / (1.0 + shear),
                  "x": x.tolist(), "v": np.asarray(line).tolist()},
        "root_offset": limit / exact - 1.0,
        "levels": list(widths),
        "layouts": layouts,
        "study_wall_time_s": time.perf_counter() - t0,
    }
