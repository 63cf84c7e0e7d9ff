# SPDX-License-Identifier: MIT
r"""Corrected beam theory for the MMB (root rotation), a second analytical reference.

Plain beam theory (:func:`verification.analytic.mmb_curve`) clamps each arm at the crack
tip. A 2D specimen's arms also rotate at the tip, which Williams (1989) and Reeder &
Crews (1990) account for by an effective crack length: ``a_I = a + χh`` for the mode-I
part and ``a_II = a + 0.42χh`` for the mode-II part, χ from
:func:`verification.analytic.williams_chi`. For ``a ≤ L`` (per unit lever load
``p_I = (3c − L)/(4L)``, ``p_II = (c + L)/L``, ``EI = E·Bh³/12``):

.. math::

    Δ = 2 p_I P a_I^3/(3EI),\quad G_I = (p_I P a_I)^2/(B\,EI),\quad
    G_{II} = 3 (p_{II} P a_{II})^2/(64 B\,EI)

(with χ = 0 these are the ``a ≤ L`` branches of :mod:`verification.analytic`), and
:math:`G_I = P^2/(2B)\,dC_I/da` with :math:`C_I = 2p_I^2 a_I^3/(3EI)` holds since
``da_I/da = 1``. The curve stops at ``a = L`` (the branch beyond is not corrected here).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .analytic import williams_chi

__all__ = ["mmb_corrected_curve"]


def mmb_corrected_curve(
    *,
    length: float,
    a0: float,
    h: float,
    B: float,
    E: float,
    nu: float,
    G_Ic: float,
    G_IIc: float,
    lever_c: float,
    criterion: str = "quadratic",
    chi: float | None = None,
    n: int = 200,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """MMB load against crack-mouth opening with root-rotation corrections, a0 ≤ a ≤ L.

    Args:
        length: Span 2L [mm].
        a0: Pre-crack length [mm], 0 < a0 < L.
        h: Arm thickness [mm].
        B: Width [mm].
        E: Young's modulus [MPa].
        nu: Poisson's ratio (for χ).
        G_Ic: Mode-I fracture energy [N/mm].
        G_IIc: Mode-II fracture energy [N/mm].
        lever_c: Lever arm c [mm], > L/3.
        criterion: ``"quadratic"`` (exponent 2) or ``"linear"`` (exponent 1).
        chi: Williams' χ; default from E and ν (0 gives plain beam theory).
        n: Points on the propagation branch.

    Returns:
        ``(delta, P, a)`` [mm, N, mm]: the linear branch (two points) then propagation.
    """
    L = length / 2.0
    if not 0.0 < a0 < L:
        raise ValueError(f"a0 must lie in (0, L = {L:g}) mm, got {a0!r}")
    if lever_c <= L / 3.0:
        raise ValueError(f"lever_c must exceed L/3 = {L / 3.0:g} mm, got {lever_c!r}")
    if criterion not in ("quadratic", "linear"):
        raise ValueError(f"criterion must be 'quadratic' or 'linear', got {criterion!r}")
    for name, value in (("h", h), ("B", B), ("E", E), ("G_Ic", G_Ic), ("G_IIc", G_IIc)):
        if not value > 0:
            raise ValueError(f"{name} must be > 0, got {value!r}")
    chi = williams_chi(E, nu) if chi is None else chi
    p_I, p_II = (3 * lever_c - L) / (4 * L), (lever_c + L) / L
    ei = E * B * h**3 / 12.0
    a = np.linspace(a0, L, n)
    a_I, a_II = a + chi * h, a + 0.42 * chi * h
    g_I = (p_I * a_I) ** 2 / (B * ei)  # G_I / P²
    g_II = 3.0 * (p_II * a_II) ** 2 / (64.0 * B * ei)
    e = 2.0 if criterion == "quadratic" else 1.0
    load = ((g_I / G_Ic) ** e + (g_II / G_IIc) ** e) ** (-1.0 / (2.0 * e))
    delta = 2.0 * p_I * load * a_I**3 / (3.0 * ei)
    return (np.concatenate([[0.0], delta]), np.concatenate([[0.0], load]),
            np.concatenate([[a0], a]))
