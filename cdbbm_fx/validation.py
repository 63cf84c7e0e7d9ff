# SPDX-License-Identifier: MIT
"""CDBBM-specific checks of a scene, run before any mesh is built.

:class:`cdbbm_fx.scene.Scene` checks what holds for every method. What depends on how the
CDBBM discretises the scene (its cohesive stiffness per area is ``cohesive.normal_stiffness``
or Eq. 32's ``E / mesh.dy``; the FE reference uses its own row height) is checked here.
"""

from __future__ import annotations

import math

import numpy as np

from .scene import Scene, SceneError

__all__ = ["check_cdbbm_scene"]


def check_cdbbm_scene(scene: Scene) -> None:
    """Raise :class:`SceneError` naming the parameter when the CDBBM cannot model ``scene``.

    The bilinear law needs its final opening ``2 G_c / σ_c`` beyond its onset opening
    ``σ_c / K_0``, i.e. ``σ_c < sqrt(2 K_0 G_c)`` for each mode (Eqs. 31–32). The built-in
    specimen mesh (:func:`cdbbm_fx.meshing.create_mesh`) needs rect or triangle cells, an
    even number of rows, and at least one crack-plane interface beyond ``a0``.
    """
    if scene.case != "cantilever" and scene.mesh.type != "file":
        _check_specimen_mesh(scene)
    if not scene.effects.cohesive:
        return
    c, m = scene.cohesive, scene.material
    dy = scene.mesh.dy
    shear_modulus = m.E / (2.0 * (1.0 + m.nu))
    modes = (
        ("sigma_c", c.sigma_c, "G_Ic", c.G_Ic, "normal_stiffness", c.normal_stiffness, m.E, "E"),
        ("tau_c", c.tau_c, "G_IIc", c.G_IIc, "shear_stiffness", c.shear_stiffness,
         shear_modulus, "G"),
    )
    where = "" if scene.source == "built-in" else f"scene file {scene.source}: "
    for strength_name, strength, energy_name, energy, k_name, k_given, modulus, mod_name in modes:
        k0 = k_given if k_given > 0.0 else modulus / dy
        source = (f"cohesive.{k_name} = {k0:g}" if k_given > 0.0
                  else f"K0 = {mod_name}/mesh.dy = {k0:g} N/mm^3 (Eq. 32)")
        bound = math.sqrt(2.0 * k0 * energy)
        if not strength < bound:
            raise SceneError(
                f"{where}cohesive.{strength_name} = {strength:g} MPa is out of range for the "
                f"bilinear law: allowed {strength_name} < sqrt(2·K0·{energy_name}) = "
                f"{bound:.4g} MPa with {source} and cohesive.{energy_name} = {energy:g} N/mm "
                f"(raise cohesive.{k_name} or cohesive.{energy_name})"
            )


def _check_specimen_mesh(scene: Scene) -> None:
    """Built-in DCB/ENF/MMB mesh: mesh type, rows, and a non-empty D-domain."""
    where = "" if scene.source == "built-in" else f"scene file {scene.source}: "
    g, m = scene.geometry, scene.mesh
    if m.type not in ("rect", "triangle"):
        raise SceneError(
            f"{where}mesh.type = {m.type!r} is not available for the {scene.case} specimen: "
            "choose one of rect, triangle (mesh.distortion perturbs either)"
        )
    rows = max(2, round(2.0 * g.half_height / m.dy))
    if rows % 2:
        raise SceneError(
            f"{where}mesh.dy = {m.dy:g}: the specimen height 2h = {2 * g.half_height:g} mm must "
            f"hold an even number of sub-block rows (got {rows}) so that the crack plane "
            "y = 0 is a row boundary"
        )
    if scene.effects.cohesive:
        nx = max(1, round(g.length / m.dx))
        mid = (np.arange(nx) + 0.5) * (g.length / nx)
        if not np.any(mid >= g.a0):
            raise SceneError(
                f"{where}effects.cohesive = true but the potential-fracture region is empty: no "
                f"crack-plane interface lies beyond geometry.a0 = {g.a0:g} mm with "
                f"mesh.dx = {m.dx:g} (allowed a0 < {mid[-1]:g} mm)"
            )
