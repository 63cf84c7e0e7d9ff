# SPDX-License-Identifier: MIT
"""CDBBM-specific checks of a scene, run before any mesh is built.

:class:`cdbbm_fx.scene.Scene` checks what holds for every method. What depends on how the
CDBBM discretises the scene (its cohesive stiffness per area is ``cohesive.normal_stiffness``
or Eq. 32's ``E / mesh.dy``; the FE reference uses its own row height) is checked here.
"""

from __future__ import annotations

import math

from .scene import Scene, SceneError

__all__ = ["check_cdbbm_scene"]


def check_cdbbm_scene(scene: Scene) -> None:
    """Raise :class:`SceneError` naming the parameter when the CDBBM cannot model ``scene``.

    The bilinear law needs its final opening ``2 G_c / σ_c`` beyond its onset opening
    ``σ_c / K_0``, i.e. ``σ_c < sqrt(2 K_0 G_c)`` for each mode (Eqs. 31–32).
    """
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
    for strength_name, strength, energy_name, energy, k_name, k_given, modulus, mod_name in modes:
        k0 = k_given if k_given > 0.0 else modulus / dy
        source = (f"cohesive.{k_name} = {k0:g}" if k_given > 0.0
                  else f"K0 = {mod_name}/mesh.dy = {k0:g} N/mm^3 (Eq. 32)")
        bound = math.sqrt(2.0 * k0 * energy)
        if not strength < bound:
            where = "" if scene.source == "built-in" else f"scene file {scene.source}: "
            raise SceneError(
                f"{where}cohesive.{strength_name} = {strength:g} MPa is out of range for the "
                f"bilinear law: allowed {strength_name} < sqrt(2·K0·{energy_name}) = "
                f"{bound:.4g} MPa with {source} and cohesive.{energy_name} = {energy:g} N/mm "
                f"(raise cohesive.{k_name} or cohesive.{energy_name})"
            )
