# SPDX-License-Identifier: MIT
r"""Bilinear traction–separation law and mixed-mode failure criterion (pure NumPy).

This module implements the constitutive law of the cohesive springs (CSs) of the CDBBM
(Sun, Chen, Yong & Chen, *Mathematics* 2024, 12, 2533, Section 5, Eqs. 31–36, Figure 4),
which is the discrete cohesive zone model of Xie & Waas (*Eng. Fract. Mech.* 73, 2006,
1783–1796). The same functions serve the CDBBM cohesive springs and the node-pair springs
of the finite-element reference model, so everything here is **per unit area**:

* openings :math:`\delta` in mm,
* tractions :math:`t` in MPa (N/mm²),
* stiffnesses per area :math:`K` in N/mm³,
* energies per area :math:`G` in N/mm.

A caller multiplies by the tributary area of each spring, :math:`A = \ell B` (mm²), to get
forces (N), spring stiffnesses (N/mm) and energies (N·mm). All functions are vectorised
over arrays of springs of shape ``(n,)``; there is no Python loop per spring.

Derivation
----------
The paper's extracted Eqs. 31–36 lost their fraction bars; they are re-derived here from
Figure 4 (a triangle in the traction–opening plane) for one mode with initial stiffness
:math:`K_0`, strength :math:`\sigma_c` and fracture energy :math:`G_c`
(normal: :math:`K_{n0}, \sigma_c, G_{Ic}`; shear: :math:`K_{s0}, \tau_c, G_{IIc}`).

1. **Openings (Eq. 31).** The peak is reached at the *onset opening*
   :math:`\delta_0 = \sigma_c / K_0` (the paper's :math:`\delta_c, \gamma_c`). The area of
   the triangle is the fracture energy, :math:`G_c = \tfrac12 \sigma_c \delta_f`, so the
   *final opening* is :math:`\delta_f = 2 G_c / \sigma_c` (the paper's
   :math:`\delta_m, \gamma_m`). A softening branch exists only if
   :math:`\delta_f > \delta_0`, i.e. :math:`\sigma_c^2 < 2 K_0 G_c`; otherwise the law
   would snap back at the material point, and :class:`BilinearLaw` refuses it.
2. **Envelope.** :math:`t_{env}(\delta) = K_0 \delta` for :math:`0 \le \delta \le \delta_0`,
   :math:`t_{env}(\delta) = \sigma_c (\delta_f - \delta)/(\delta_f - \delta_0)` for
   :math:`\delta_0 < \delta < \delta_f`, and 0 for :math:`\delta \ge \delta_f`.
3. **History and secant (Eqs. 33–34).** The history variable of a mode is the largest
   opening ever reached, :math:`\kappa = \max_{\tau \le t} \delta(\tau)` (normal: positive
   part of the opening; shear: its absolute value); it never decreases. The secant
   stiffness is :math:`k_{sec}(\kappa) = K_0` for :math:`\kappa \le \delta_0` and
   :math:`k_{sec}(\kappa) = t_{env}(\kappa)/\kappa
   = \frac{\sigma_c}{\kappa}\,\frac{\delta_f - \kappa}{\delta_f - \delta_0}` beyond
   (Eqs. 33/34, with :math:`d = \kappa`), zero for :math:`\kappa \ge \delta_f`. The
   traction is :math:`t = k_{sec}(\kappa)\,\delta`: unloading and reloading follow the
   secant to the origin. Shear is odd in the opening; a compressive normal opening
   (:math:`\delta_n < 0`) never softens and carries :math:`t_n = K_{comp}\,\delta_n`
   (:math:`K_{comp} = K_{n0}` unless set).
4. **Consistent tangent.** With the history :math:`\kappa_{old}` of the last converged
   state, :math:`\partial t / \partial \delta = -\sigma_c/(\delta_f - \delta_0)` when the
   spring is loading on the softening branch (:math:`\delta \ge \kappa_{old}` and
   :math:`\delta_0 < \delta < \delta_f`) and the secant otherwise.
5. **Energies and mixed mode (Eqs. 35–36).** The energy absorbed per area in a mode is the
   area under the envelope up to :math:`\kappa`:
   :math:`G(\kappa) = \tfrac12 K_0 \kappa^2` for :math:`\kappa \le \delta_0`, and
   :math:`G(\kappa) = G_c - \tfrac12\, t_{env}(\kappa)\,(\delta_f - \kappa)` beyond (the
   fracture energy minus the triangle still ahead), which is continuous at
   :math:`\delta_0` and equals :math:`G_c` from :math:`\delta_f` on. The spring fails when
   :math:`(G_I/G_{Ic})^p + (G_{II}/G_{IIc})^p \ge 1` (Eq. 35 with :math:`p = 2`; the
   linear form :math:`p = 1` is offered too), or, with the Benzeggagh–Kenane criterion,
   when :math:`G_T = G_I + G_{II} \ge G_c(\beta)` (below), or when either
   :math:`\kappa` reaches its :math:`\delta_f`.

Benzeggagh–Kenane criterion
---------------------------
Benzeggagh & Kenane (*Compos. Sci. Technol.* 56, 1996, 439–449) fit the mixed-mode
toughness of laminates as a function of the mode ratio :math:`\beta = G_{II}/G_T`,

.. math::

    G_c(\beta) = G_{Ic} + (G_{IIc} - G_{Ic})\,\beta^{\eta}

(``cohesive.criterion = bk``, ``cohesive.bk_eta`` = η; the default of Abaqus' and MOOSE's
cohesive laws). Its criterion value is :math:`f = G_T/G_c(\beta)` (0 where
:math:`G_T = 0`): 1 at failure, :math:`G_I/G_{Ic}` in pure mode I and
:math:`G_{II}/G_{IIc}` in pure mode II, like the power law. η → 0 gives :math:`G_c =
G_{IIc}` for any mode-II content, η → ∞ gives :math:`G_c = G_{Ic}` short of pure mode II.
On a proportional opening path the work done on a spring at failure is then
:math:`G_T = G_c(\beta)` per area, unless the normal law is exhausted first
(:math:`\kappa_n = \delta_{fn}`, work :math:`G_{Ic} + G_{II} < G_c(\beta)`): once
:math:`G_I = G_{Ic}` the criterion needs :math:`G_{II} \ge (G_{IIc} - G_{Ic})\beta^\eta`,
which a mode-I-dominated path may not supply for a small η (η = 1 needs
:math:`G_T \ge G_{IIc} - G_{Ic}`; any η < 1 fails so near pure mode I). The shear law
cannot end first when :math:`G_{IIc} \ge G_{Ic}` (:math:`G_T \ge G_{IIc} \ge G_c`). The mode
ratio is an energy ratio, so the criterion needs :attr:`EnergyMeasure.WORK`. The coupled
law (:mod:`cdbbm_fx.laws.coupled`) uses the same :math:`G_c(\beta)` for its mixed-mode
final opening.

Choice about Eq. 36
-------------------
The paper prints :math:`G_I = (d_n - \delta_c)/(\delta_m - \delta_c)\,G_{Ic}` (and the
analogue for shear): a measure linear in the opening that is zero at the onset of
softening and ignores the elastic energy :math:`\tfrac12 \sigma_c \delta_0`. It is not an
energy release rate, so it contradicts the energy meaning Eq. 35 gives to
:math:`G_I, G_{II}`; it makes a mixed-mode spring fail later than the energy form does,
and it cannot fail a spring that is still elastic in both modes. The default,
:attr:`EnergyMeasure.WORK`, is the energy form of item 5 (Xie & Waas 2006). The printed
form is available as :attr:`EnergyMeasure.PAPER_EQ36` so the two can be compared; it is
clipped to :math:`[0, G_c]`. The choice affects only *when* a spring fails; the
dissipated energy is always computed from the work.

Failure and dissipation
-----------------------
Failure is sticky. A failed spring carries no shear traction and no tensile traction; it
carries the compressive normal traction :math:`K_{comp}\,\delta_n` (a contact-like
penalty) if ``compression_after_failure`` is true (the FE reference) and nothing if it is
false (the CDBBM hands compression over to its contact module). The histories of a failed
spring are frozen at the values they had when it failed. (With the work measure the
criterion is flat at :math:`\delta_f` in pure mode, so a spring within about
:math:`\sqrt{\varepsilon}\,\delta_f` of :math:`\delta_f` fails by rounding; the energy
not absorbed is of order :math:`\varepsilon\,G_c`.)

The energy dissipated per area by an intact spring is
:math:`\sum_{modes} \big[G(\kappa) - \tfrac12 k_{sec}(\kappa)\kappa^2\big]` (the area
between the envelope and the secant). When a spring fails, the elastic energy it stores
at that moment, :math:`\tfrac12 k_{sec}\delta^2` per mode (tensile and shear parts only),
is released at once and counted as dissipated, so its dissipated energy is fixed at
:math:`\sum_{modes} \big[G(\kappa) - \tfrac12 k_{sec}(\kappa)(\kappa^2 - \delta^2)\big]`,
which is the total work done on the spring. "At that moment" is the point of the opening
path from the last evaluated state (:attr:`CohesiveState.normal_opening`,
:attr:`~CohesiveState.shear_opening`) to the new openings where the failure measure reaches
1, not the end of the path: an implicit step that removes a spring leaves it opened further
than it ever resisted (``_work_to_failure``). This is :math:`\sum_{modes} G(\kappa)` when
every mode is at its largest opening at failure (pure-mode and proportional paths), and
:math:`G_c` per mode that reached :math:`\delta_f`. The value is stored in
:attr:`CohesiveState.failure_energy` because it depends on the openings at failure, which
the histories alone do not record.

Damage for output is :math:`d = 1 - k_{sec}/K_0` per mode, combined as the larger of the
two; a failed spring has damage 1.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from typing import Any, NamedTuple, Self

import numpy as np
import numpy.typing as npt

__all__ = [
    "BilinearLaw",
    "CohesiveResponse",
    "CohesiveState",
    "EnergyMeasure",
    "MixedModeCriterion",
    "MixedModeLaw",
    "ModeMix",
    "book_failures",
    "dissipated_energy_density",
    "evaluate_cohesive",
    "failure_progress",
    "opening_direction",
    "rank_maximum",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


class MixedModeCriterion(Enum):
    r"""Mixed-mode failure criterion: the power law of the paper's Eq. 35, or BK.

    Power law: the spring fails when :math:`(G_I/G_{Ic})^p + (G_{II}/G_{IIc})^p \ge 1`.
    BK: when :math:`G_T \ge G_{Ic} + (G_{IIc} - G_{Ic})(G_{II}/G_T)^\eta` (module
    docstring; η is :attr:`MixedModeLaw.bk_eta`).
    """

    QUADRATIC = 2
    """:math:`p = 2`, the paper's Eq. 35 (default)."""
    LINEAR = 1
    """:math:`p = 1`."""
    BK = "bk"
    """Benzeggagh–Kenane (1996)."""

    @property
    def is_power_law(self) -> bool:
        """Whether the criterion is the power law of Eq. 35."""
        return self is not MixedModeCriterion.BK

    @property
    def power(self) -> int:
        """The exponent :math:`p` of the power-law criterion (ValueError for BK)."""
        if not self.is_power_law:
            raise ValueError("the Benzeggagh–Kenane criterion has no power p")
        return int(self.value)

    @classmethod
    def from_name(cls, name: str) -> MixedModeCriterion:
        """The criterion of ``cohesive.criterion``: ``quadratic``, ``linear`` or ``bk``."""
        try:
            return {"quadratic": cls.QUADRATIC, "linear": cls.LINEAR, "bk": cls.BK}[name]
        except KeyError:
            raise ValueError(f"cohesive.criterion = {name!r}: choose quadratic, linear or "
                             "bk") from None


class ModeMix(Enum):
    """How the coupled law with BK measures a spring's mode mix (``cohesive.mode_mix``).

    Abaqus' ``MODE MIX RATIO`` choice for BK damage evolution.
    """

    TRACTION = "traction"
    """From the current openings: the final opening follows the current mixity
    (:mod:`cdbbm_fx.laws.coupled`, Camanho & Dávila 2002; default)."""
    ENERGY = "energy"
    """From the dissipated energies: the spring fails when it has dissipated the BK
    toughness of its own dissipation ratio (:mod:`cdbbm_fx.laws.energy_mix`)."""

    @classmethod
    def from_name(cls, name: str) -> ModeMix:
        """The mode mix of ``cohesive.mode_mix``: ``traction`` or ``energy``."""
        try:
            return cls(name)
        except ValueError:
            raise ValueError(f"cohesive.mode_mix = {name!r}: choose traction or energy"
                             ) from None


class EnergyMeasure(Enum):
    """Measure of the per-mode energies :math:`G_I, G_{II}` fed to the criterion.

    See the module docstring, "Choice about Eq. 36".
    """

    WORK = "work"
    """Energy absorbed per area, the area under the envelope up to :math:`\\kappa`."""
    PAPER_EQ36 = "paper_eq36"
    """The paper's printed Eq. 36: :math:`G_c\\,(\\kappa - \\delta_0)/(\\delta_f - \\delta_0)`,
    clipped to :math:`[0, G_c]`."""


def _check_positive_finite(owner: str, name: str, value: object) -> float:
    """Return ``value`` as a float, or raise naming the field if not positive and finite."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{owner}.{name} must be a real number, got {value!r}")
    x = float(value)
    if not np.isfinite(x) or x <= 0.0:
        raise ValueError(f"{owner}.{name} must be positive and finite, got {x!r}")
    return x


@dataclass(frozen=True)
class BilinearLaw:
    r"""Bilinear (triangular) traction–separation law of one mode (paper Eqs. 31–34).

    Args:
        stiffness: Initial stiffness per area :math:`K_0` (N/mm³).
        strength: Cohesive strength :math:`\sigma_c` or :math:`\tau_c` (MPa).
        fracture_energy: Critical energy release rate :math:`G_c` (N/mm).

    Raises:
        ValueError: If a field is not positive and finite, or if
            :math:`\sigma_c^2 \ge 2 K_0 G_c` (no softening branch: snap-back).
        TypeError: If a field is not a real number.
    """

    stiffness: float
    strength: float
    fracture_energy: float

    def __post_init__(self) -> None:
        for name in ("stiffness", "strength", "fracture_energy"):
            object.__setattr__(
                self, name, _check_positive_finite("BilinearLaw", name, getattr(self, name))
            )
        d0, df = self.onset_opening, self.final_opening
        if not df > d0:
            raise ValueError(
                "BilinearLaw: final opening 2*fracture_energy/strength = "
                f"{df:.6g} mm must exceed onset opening strength/stiffness = {d0:.6g} mm, "
                "i.e. strength**2 < 2*stiffness*fracture_energy is required "
                f"({self.strength**2:.6g} >= {2.0 * self.stiffness * self.fracture_energy:.6g}"
                "): the law would be snap-back at the material point. Raise the stiffness "
                "(refine the mesh: K0 = E/h), or lower the strength."
            )

    @property
    def onset_opening(self) -> float:
        r"""Opening at peak traction :math:`\delta_0 = \sigma_c/K_0` (mm), paper's δc."""
        return self.strength / self.stiffness

    @property
    def final_opening(self) -> float:
        r"""Opening at zero traction :math:`\delta_f = 2 G_c/\sigma_c` (mm), paper's δm."""
        return 2.0 * self.fracture_energy / self.strength

    @property
    def softening_slope(self) -> float:
        r"""Slope of the softening branch :math:`-\sigma_c/(\delta_f - \delta_0)` (N/mm³)."""
        return -self.strength / (self.final_opening - self.onset_opening)

    def envelope(self, opening: npt.ArrayLike) -> FloatArray:
        r"""Traction on the monotonic-loading envelope.

        The envelope is odd in the opening: :math:`t = \mathrm{sign}(\delta)\,
        t_{env}(|\delta|)`. (Compression of the normal mode is handled by
        :class:`MixedModeLaw`, not here.)

        Args:
            opening: Opening :math:`\delta` (mm), any shape.

        Returns:
            Traction (MPa), same shape as ``opening``.
        """
        s = np.asarray(opening, dtype=np.float64)
        m = np.abs(s)
        d0, df = self.onset_opening, self.final_opening
        soft = self.strength * (df - m) / (df - d0)
        t = np.where(m <= d0, self.stiffness * m, np.where(m < df, soft, 0.0))
        return np.asarray(np.copysign(t, s), dtype=np.float64)

    def energy(self, kappa: npt.ArrayLike) -> FloatArray:
        r"""Energy per area absorbed up to the history :math:`\kappa` (area under envelope).

        :math:`G(\kappa) = \tfrac12 K_0\kappa^2` for :math:`\kappa \le \delta_0`,
        :math:`G_c - \tfrac12 t_{env}(\kappa)(\delta_f - \kappa)` beyond, :math:`G_c` from
        :math:`\delta_f` on.

        Args:
            kappa: Largest opening reached (mm), any shape; its absolute value is used.

        Returns:
            Energy per area (N/mm), same shape as ``kappa``.
        """
        m = np.abs(np.asarray(kappa, dtype=np.float64))
        d0, df = self.onset_opening, self.final_opening
        t = self.envelope(m)
        remaining = 0.5 * t * np.maximum(df - m, 0.0)
        g = np.where(m <= d0, 0.5 * self.stiffness * m * m, self.fracture_energy - remaining)
        return np.asarray(g, dtype=np.float64)

    def paper_energy(self, kappa: npt.ArrayLike) -> FloatArray:
        r"""The paper's printed Eq. 36 measure :math:`G_c (\kappa-\delta_0)/(\delta_f-\delta_0)`.

        Clipped to :math:`[0, G_c]`: zero up to the onset of softening, :math:`G_c` from
        :math:`\delta_f` on. Not an energy; see the module docstring.

        Args:
            kappa: Largest opening reached (mm), any shape; its absolute value is used.

        Returns:
            The measure (N/mm), same shape as ``kappa``.
        """
        m = np.abs(np.asarray(kappa, dtype=np.float64))
        d0, df = self.onset_opening, self.final_opening
        ratio = np.clip((m - d0) / (df - d0), 0.0, 1.0)
        return np.asarray(self.fracture_energy * ratio, dtype=np.float64)

    def secant(self, kappa: npt.ArrayLike) -> FloatArray:
        r"""Secant stiffness per area for the history :math:`\kappa` (paper Eqs. 33/34).

        Args:
            kappa: Largest opening reached (mm), any shape; its absolute value is used.

        Returns:
            :math:`K_0` for :math:`\kappa \le \delta_0`, :math:`t_{env}(\kappa)/\kappa`
            beyond, 0 from :math:`\delta_f` on (N/mm³), same shape as ``kappa``.
        """
        m = np.abs(np.asarray(kappa, dtype=np.float64))
        t = self.envelope(m)
        k = np.full(m.shape, self.stiffness, dtype=np.float64)
        np.divide(t, m, out=k, where=m > self.onset_opening)
        return k

    def dissipated(self, kappa: npt.ArrayLike) -> FloatArray:
        r"""Energy per area dissipated at history :math:`\kappa`, intact spring.

        :math:`G(\kappa) - \tfrac12 k_{sec}(\kappa)\kappa^2`: the area between the envelope
        and the secant.

        Args:
            kappa: Largest opening reached (mm), any shape; its absolute value is used.

        Returns:
            Energy per area (N/mm), same shape as ``kappa``.
        """
        m = np.abs(np.asarray(kappa, dtype=np.float64))
        return np.asarray(self.energy(m) - 0.5 * self.secant(m) * m * m, dtype=np.float64)


@dataclass(frozen=True)
class MixedModeLaw:
    r"""Normal and shear bilinear laws with a mixed-mode failure criterion (Eqs. 31–36).

    Args:
        normal: Law of the normal (mode I) spring: :math:`K_{n0}, \sigma_c, G_{Ic}`.
        shear: Law of the shear (mode II) spring: :math:`K_{s0}, \tau_c, G_{IIc}`.
        criterion: Power of the criterion (Eq. 35); quadratic by default.
        energy_measure: Measure of :math:`G_I, G_{II}` in the criterion (Eq. 36 choice).
        compression_stiffness: Stiffness per area :math:`K_{comp}` under a compressive
            normal opening (N/mm³); ``None`` means :math:`K_{n0}`.
        compression_after_failure: Whether a failed spring still carries compressive normal
            traction :math:`K_{comp}\,\delta_n` (True: FE reference; False: the CDBBM,
            which hands compression to its contact module).
        coupled: False (the paper): independent laws per mode, removal when the criterion
            is met. True: one damage variable for both modes whose tractions reach zero at
            the mixed-mode final opening of the same criterion
            (:mod:`cdbbm_fx.laws.coupled`).
        bk_eta: Exponent η of the BK criterion (used with ``criterion = BK`` only).
        mode_mix: How the coupled law with BK measures the mode mix (:class:`ModeMix`);
            :attr:`ModeMix.ENERGY` needs ``coupled`` and ``criterion = BK``.

    Raises:
        TypeError: If a field has the wrong type.
        ValueError: If ``compression_stiffness`` or ``bk_eta`` is not positive and finite,
            if BK is asked for with the paper's Eq. 36 measure (its mode ratio is an
            energy ratio), or if the coupled law with BK would have a mixed-mode final
            opening at or before its onset (:func:`cdbbm_fx.laws.coupled.check_coupled`).
    """

    normal: BilinearLaw
    shear: BilinearLaw
    criterion: MixedModeCriterion = MixedModeCriterion.QUADRATIC
    energy_measure: EnergyMeasure = EnergyMeasure.WORK
    compression_stiffness: float | None = None
    compression_after_failure: bool = True
    coupled: bool = False
    bk_eta: float = 2.0
    mode_mix: ModeMix = ModeMix.TRACTION

    def __post_init__(self) -> None:
        for name in ("normal", "shear"):
            if not isinstance(getattr(self, name), BilinearLaw):
                raise TypeError(
                    f"MixedModeLaw.{name} must be a BilinearLaw, got {getattr(self, name)!r}"
                )
        if not isinstance(self.criterion, MixedModeCriterion):
            raise TypeError(
                f"MixedModeLaw.criterion must be a MixedModeCriterion, got {self.criterion!r}"
            )
        if not isinstance(self.energy_measure, EnergyMeasure):
            raise TypeError(
                "MixedModeLaw.energy_measure must be an EnergyMeasure, "
                f"got {self.energy_measure!r}"
            )
        if self.compression_stiffness is not None:
            object.__setattr__(
                self,
                "compression_stiffness",
                _check_positive_finite(
                    "MixedModeLaw", "compression_stiffness", self.compression_stiffness
                ),
            )
        if not isinstance(self.compression_after_failure, (bool, np.bool_)):
            raise TypeError(
                "MixedModeLaw.compression_after_failure must be a bool, "
                f"got {self.compression_after_failure!r}"
            )
        object.__setattr__(self, "compression_after_failure", bool(self.compression_after_failure))
        if not isinstance(self.coupled, (bool, np.bool_)):
            raise TypeError(f"MixedModeLaw.coupled must be a bool, got {self.coupled!r}")
        object.__setattr__(self, "coupled", bool(self.coupled))
        object.__setattr__(self, "bk_eta",
                           _check_positive_finite("MixedModeLaw", "bk_eta", self.bk_eta))
        if not isinstance(self.mode_mix, ModeMix):
            raise TypeError(f"MixedModeLaw.mode_mix must be a ModeMix, got {self.mode_mix!r}")
        if self.mode_mix is ModeMix.ENERGY and (not self.coupled
                                                 or self.criterion.is_power_law):
            raise ValueError("MixedModeLaw: mode_mix = energy needs the coupled law "
                             "(cohesive.mixed_mode = coupled) with the BK criterion "
                             "(cohesive.criterion = bk)")
        if not self.criterion.is_power_law:
            if self.energy_measure is not EnergyMeasure.WORK:
                raise ValueError("MixedModeLaw: the BK criterion needs the work measure "
                                 "(its mode ratio G_II/G_T is a ratio of energies)")
            if self.coupled:
                from cdbbm_fx.laws.coupled import check_coupled

                check_coupled(self)

    @property
    def effective_compression_stiffness(self) -> float:
        """Stiffness per area under compression :math:`K_{comp}` (N/mm³)."""
        if self.compression_stiffness is None:
            return self.normal.stiffness
        return self.compression_stiffness

    def mode_energies(
        self, kappa_normal: npt.ArrayLike, kappa_shear: npt.ArrayLike
    ) -> tuple[FloatArray, FloatArray]:
        """Per-mode energies :math:`G_I, G_{II}` in the selected :class:`EnergyMeasure`.

        Args:
            kappa_normal: Normal history (mm).
            kappa_shear: Shear history (mm).

        Returns:
            ``(G_I, G_II)`` (N/mm), shaped like the inputs.
        """
        if self.energy_measure is EnergyMeasure.WORK:
            return self.normal.energy(kappa_normal), self.shear.energy(kappa_shear)
        return self.normal.paper_energy(kappa_normal), self.shear.paper_energy(kappa_shear)

    def criterion_value(
        self, kappa_normal: npt.ArrayLike, kappa_shear: npt.ArrayLike
    ) -> FloatArray:
        """Left side of Eq. 35, :math:`(G_I/G_{Ic})^p + (G_{II}/G_{IIc})^p` (dimensionless).

        Args:
            kappa_normal: Normal history (mm).
            kappa_shear: Shear history (mm).

        Returns:
            The criterion value; the spring fails where it is ``>= 1``.
        """
        g1, g2 = self.mode_energies(kappa_normal, kappa_shear)
        return self.failure_value(g1, g2)

    def failure_value(self, G_I: FloatArray, G_II: FloatArray) -> FloatArray:
        r"""The criterion's value for mode energies ``G_I, G_II`` [N/mm]: 1 at failure.

        Power law: :math:`(G_I/G_{Ic})^p + (G_{II}/G_{IIc})^p` (Eq. 35). BK:
        :math:`G_T/G_c(\beta)` with :math:`\beta = G_{II}/G_T` (0 where :math:`G_T = 0`).
        """
        gic, giic = self.normal.fracture_energy, self.shear.fracture_energy
        if self.criterion.is_power_law:
            p = self.criterion.power
            return np.asarray((G_I / gic) ** p + (G_II / giic) ** p, dtype=np.float64)
        total = np.asarray(G_I + G_II, dtype=np.float64)
        beta = np.divide(G_II, total, out=np.zeros(total.shape), where=total > 0.0)
        return np.asarray(total / self.bk_toughness(beta), dtype=np.float64)

    def bk_toughness(self, beta: npt.ArrayLike) -> FloatArray:
        r"""BK mixed-mode toughness :math:`G_{Ic} + (G_{IIc} - G_{Ic})\beta^\eta` [N/mm].

        Args:
            beta: Mode ratio :math:`G_{II}/G_T` in [0, 1].
        """
        gic, giic = self.normal.fracture_energy, self.shear.fracture_energy
        b = np.asarray(beta, dtype=np.float64)
        return np.asarray(gic + (giic - gic) * b**self.bk_eta, dtype=np.float64)

    @classmethod
    def from_parameters(
        cls,
        *,
        sigma_c: float,
        tau_c: float,
        G_Ic: float,
        G_IIc: float,
        normal_stiffness: float | None = None,
        shear_stiffness: float | None = None,
        E: float | None = None,
        nu: float | None = None,
        G: float | None = None,
        block_height: float | None = None,
        criterion: MixedModeCriterion = MixedModeCriterion.QUADRATIC,
        energy_measure: EnergyMeasure = EnergyMeasure.WORK,
        compression_stiffness: float | None = None,
        compression_after_failure: bool = True,
        coupled: bool = False,
        bk_eta: float = 2.0,
        mode_mix: ModeMix = ModeMix.TRACTION,
    ) -> Self:
        r"""Build the law from material and cohesive parameters (Eqs. 31–32).

        Stiffnesses per area are either given (``normal_stiffness``, ``shear_stiffness``)
        or derived from the paper's Eq. 32, :math:`k_{r0} = E B r`, :math:`k_{s0} = G B r`
        with :math:`r = w/h` the width-to-height ratio of a sub-block: per tributary area
        :math:`A = w B` this is :math:`K_{n0} = E/h` and :math:`K_{s0} = G/h`, with
        ``block_height`` = :math:`h`. :math:`G` is given, or :math:`E/(2(1+\nu))`.

        Args:
            sigma_c: Normal cohesive strength (MPa).
            tau_c: Shear cohesive strength (MPa).
            G_Ic: Mode-I fracture energy (N/mm).
            G_IIc: Mode-II fracture energy (N/mm).
            normal_stiffness: :math:`K_{n0}` (N/mm³); else ``E/block_height``.
            shear_stiffness: :math:`K_{s0}` (N/mm³); else ``G/block_height``.
            E: Young's modulus (MPa).
            nu: Poisson's ratio (-), used for :math:`G` when ``G`` is not given.
            G: Shear modulus (MPa).
            block_height: Sub-block (or element) height :math:`h` normal to the interface
                (mm).
            criterion: See :class:`MixedModeLaw`.
            energy_measure: See :class:`MixedModeLaw`.
            compression_stiffness: See :class:`MixedModeLaw` (N/mm³).
            compression_after_failure: See :class:`MixedModeLaw`.
            coupled: See :class:`MixedModeLaw`.
            bk_eta: See :class:`MixedModeLaw`.
            mode_mix: See :class:`MixedModeLaw`.

        Returns:
            The law.

        Raises:
            ValueError: If a parameter is missing or invalid; the message names it.
        """
        owner = "MixedModeLaw.from_parameters"

        def per_height(modulus_name: str, modulus: float) -> float:
            # Eq. 32 per tributary area: k0/(w B) = modulus·r/w = modulus/h.
            if block_height is None:
                raise ValueError(
                    f"{owner}: block_height is required to derive a stiffness from "
                    f"{modulus_name}, unless normal_stiffness and shear_stiffness are given"
                )
            h = _check_positive_finite(owner, "block_height", block_height)
            return _check_positive_finite(owner, modulus_name, modulus) / h

        if normal_stiffness is None:
            if E is None:
                raise ValueError(f"{owner}: give normal_stiffness, or E and block_height")
            normal_stiffness = per_height("E", E)
        if shear_stiffness is None:
            if G is not None and nu is not None:
                raise ValueError(f"{owner}: give either G or nu, not both")
            if G is None:
                if E is None or nu is None:
                    raise ValueError(
                        f"{owner}: give shear_stiffness, or G (or E and nu) and block_height"
                    )
                e = _check_positive_finite(owner, "E", E)
                if isinstance(nu, bool) or not (-1.0 < float(nu) <= 0.5):
                    raise ValueError(f"{owner}: nu must lie in (-1, 0.5], got {nu!r}")
                G = e / (2.0 * (1.0 + float(nu)))
            shear_stiffness = per_height("G", G)
        modes = {
            "normal": ("normal_stiffness", normal_stiffness, "sigma_c", sigma_c, "G_Ic", G_Ic),
            "shear": ("shear_stiffness", shear_stiffness, "tau_c", tau_c, "G_IIc", G_IIc),
        }
        laws: dict[str, BilinearLaw] = {}
        for mode, (kn, k, sn, s, gn, g) in modes.items():
            k = _check_positive_finite(owner, kn, k)
            s = _check_positive_finite(owner, sn, s)
            g = _check_positive_finite(owner, gn, g)
            try:
                laws[mode] = BilinearLaw(stiffness=k, strength=s, fracture_energy=g)
            except ValueError as err:
                raise ValueError(f"{owner}: {mode} mode ({kn}, {sn}, {gn}): {err}") from err
        return cls(
            normal=laws["normal"],
            shear=laws["shear"],
            criterion=criterion,
            energy_measure=energy_measure,
            compression_stiffness=compression_stiffness,
            compression_after_failure=compression_after_failure,
            coupled=coupled,
            bk_eta=bk_eta,
            mode_mix=mode_mix,
        )


@dataclass
class CohesiveState:
    """History of an array of cohesive springs, all arrays of shape ``(n,)``.

    Args:
        kappa_normal: Largest positive normal opening reached (mm), frozen at failure.
        kappa_shear: Largest absolute shear opening reached (mm), frozen at failure.
        failed: Whether the spring has failed (sticky).
        failure_energy: Energy per area dissipated by each failed spring, fixed when it
            failed (N/mm); 0 for intact springs and for springs created failed (pre-cracks).
            ``None`` means zeros.
        normal_opening: Normal opening δ_n (mm) this state was evaluated at (signed);
            the start of the opening path of the next evaluation. ``None`` means zeros.
        shear_opening: Shear opening δ_s (mm) this state was evaluated at (signed).
            ``None`` means zeros.
        damage: Damage history d in [0, 1] of the coupled law (``MixedModeLaw.coupled``);
            unused otherwise. ``None`` means zeros.
        dissipated: Energy per area dissipated so far (N/mm) under the coupled law; unused
            otherwise. ``None`` means zeros.

    Under the coupled law's energy mode mix (:class:`ModeMix`), ``failure_energy`` of an
    intact spring holds the mode-II share of ``dissipated`` (N/mm,
    :mod:`cdbbm_fx.laws.energy_mix`); at failure it becomes the failure energy.

    Raises:
        ValueError: If the arrays are not 1-D of one length, or a history is negative or
            not finite.
    """

    kappa_normal: FloatArray
    kappa_shear: FloatArray
    failed: BoolArray
    failure_energy: FloatArray | None = None
    normal_opening: FloatArray | None = None
    shear_opening: FloatArray | None = None
    damage: FloatArray | None = None
    dissipated: FloatArray | None = None

    def __post_init__(self) -> None:
        self.kappa_normal = np.array(self.kappa_normal, dtype=np.float64)
        self.kappa_shear = np.array(self.kappa_shear, dtype=np.float64)
        self.failed = np.array(self.failed, dtype=np.bool_)
        n = self.kappa_normal.shape
        for name in ("failure_energy", "normal_opening", "shear_opening", "damage",
                     "dissipated"):
            value = getattr(self, name)
            setattr(self, name, np.zeros(n, dtype=np.float64) if value is None
                    else np.array(value, dtype=np.float64))
        if not (np.all(np.isfinite(self.normal_opening))
                and np.all(np.isfinite(self.shear_opening))):
            raise ValueError("CohesiveState openings must be finite")
        for name in ("kappa_normal", "kappa_shear", "failed", "failure_energy",
                     "normal_opening", "shear_opening", "damage", "dissipated"):
            a = getattr(self, name)
            if a.ndim != 1 or a.shape != n:
                raise ValueError(
                    f"CohesiveState.{name} must have shape {n} like kappa_normal (1-D), "
                    f"got {a.shape}"
                )
        for name in ("kappa_normal", "kappa_shear", "failure_energy", "damage", "dissipated"):
            a = getattr(self, name)
            if not np.all(np.isfinite(a)) or np.any(a < 0.0):
                raise ValueError(f"CohesiveState.{name} must be finite and non-negative")

    @classmethod
    def intact(cls, n: int) -> Self:
        """State of ``n`` virgin springs (zero histories, none failed)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise ValueError(f"CohesiveState.intact: n must be a non-negative integer, got {n!r}")
        return cls(
            kappa_normal=np.zeros(n, dtype=np.float64),
            kappa_shear=np.zeros(n, dtype=np.float64),
            failed=np.zeros(n, dtype=np.bool_),
            failure_energy=np.zeros(n, dtype=np.float64),
        )

    @property
    def size(self) -> int:
        """Number of springs ``n``."""
        return int(self.kappa_normal.shape[0])

    @classmethod
    def trusted(cls, **arrays: FloatArray | BoolArray) -> Self:
        """A state from arrays the law has just made, taken as they are.

        Every field, of checked shapes and dtypes: no copies and checks of the
        constructor.

        For the hot path of :func:`evaluate_cohesive` and :meth:`copy`; anything built
        from outside data goes through the constructor.
        """
        state = object.__new__(cls)
        state.__dict__.update(arrays)
        return state

    def copy(self) -> Self:
        """A deep copy (independent arrays)."""
        # every field is an array once constructed (__post_init__ fills the None ones)
        return type(self).trusted(**{name: np.array(value, copy=True)
                                     for name, value in self.__dict__.items()})


class CohesiveResponse(NamedTuple):
    """Response of an array of cohesive springs, all arrays of shape ``(n,)``.

    Multiply tractions, stiffnesses and energies by the tributary area (mm²) to get N,
    N/mm and N·mm.
    """

    normal_traction: FloatArray
    """Normal traction :math:`t_n` (MPa), positive in tension."""
    shear_traction: FloatArray
    """Shear traction :math:`t_s` (MPa), sign of the shear opening."""
    normal_secant: FloatArray
    """:math:`t_n/\\delta_n` (N/mm³): secant of the history, or :math:`K_{comp}`."""
    shear_secant: FloatArray
    """:math:`t_s/\\delta_s` (N/mm³)."""
    normal_tangent: FloatArray
    """:math:`\\partial t_n/\\partial\\delta_n` for the input history (N/mm³)."""
    shear_tangent: FloatArray
    """:math:`\\partial t_s/\\partial\\delta_s` for the input history (N/mm³)."""
    damage: FloatArray
    """Combined damage :math:`\\max(d_n, d_s)` in [0, 1]; 1 for failed springs."""
    G_I: FloatArray
    """Mode-I energy in the law's :class:`EnergyMeasure` (N/mm), trial history."""
    G_II: FloatArray
    """Mode-II energy in the law's :class:`EnergyMeasure` (N/mm), trial history."""
    criterion_value: FloatArray
    """:math:`(G_I/G_{Ic})^p + (G_{II}/G_{IIc})^p`, frozen at failure."""
    newly_failed: BoolArray
    """Springs that failed in this evaluation."""
    normal_damage: FloatArray
    """:math:`d_n = 1 - k_{sec,n}/K_{n0}`; 1 for failed springs."""
    shear_damage: FloatArray
    """:math:`d_s = 1 - k_{sec,s}/K_{s0}`; 1 for failed springs."""
    normal_shear_tangent: FloatArray | None = None
    """:math:`\\partial t_n/\\partial\\delta_s` (N/mm³); zero but for the coupled law."""
    shear_normal_tangent: FloatArray | None = None
    """:math:`\\partial t_s/\\partial\\delta_n` (N/mm³); zero but for the coupled law."""


def _as_openings(name: str, value: npt.ArrayLike, n: int) -> FloatArray:
    a = np.asarray(value, dtype=np.float64)
    if a.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},) like the state, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def evaluate_cohesive(
    law: MixedModeLaw,
    normal_opening: npt.ArrayLike,
    shear_opening: npt.ArrayLike,
    state: CohesiveState,
    *,
    book_failures: bool = True,
    reduce_max: Callable[[float], float] | None = None,
) -> tuple[CohesiveResponse, CohesiveState]:
    r"""Tractions, stiffnesses and failure of an array of springs for given openings.

    The input ``state`` is the last converged history and is not modified. The returned
    state is the *trial* state, with the histories updated by these openings and the
    springs that fail here marked failed; accept it when the step converges.

    Args:
        law: The mixed-mode law.
        normal_opening: Normal openings :math:`\delta_n` (mm), shape ``(n,)``, positive in
            tension.
        shear_opening: Shear openings :math:`\delta_s` (mm), shape ``(n,)``.
        state: History before these openings.
        book_failures: Compute the failure energy of the springs that fail here (the work
            up to their failure point, :func:`book_failures`). An iteration that accepts
            only its last trial can leave it out and book the accepted trial once.
        reduce_max: The largest value of a float over the other ranks' springs evaluated
            at the same time (a collective ``allreduce(MAX)``), or None: the coupled law's
            energy mode mix takes its step's sub-interval count over all springs evaluated
            together, which are the rank's only (:func:`cdbbm_fx.laws.coupled._energy_rule`).
            Give it when every rank evaluates its springs here at once, so that a parallel
            run repeats the serial one.

    Returns:
        ``(response, trial_state)``.

    Raises:
        ValueError: If an opening has the wrong shape or is not finite.
    """
    n = state.size
    dn = _as_openings("normal_opening", normal_opening, n)
    ds = _as_openings("shear_opening", shear_opening, n)
    if law.coupled:
        from cdbbm_fx.laws.coupled import evaluate_coupled

        return evaluate_coupled(law, dn, ds, state, reduce_max)
    lan, las = law.normal, law.shear
    failed_old = state.failed
    kn_old, ks_old = state.kappa_normal, state.kappa_shear
    dn_pos = np.maximum(dn, 0.0)
    ds_abs = np.abs(ds)

    # History (irreversible; frozen once failed).
    kn = np.where(failed_old, kn_old, np.maximum(kn_old, dn_pos))
    ks = np.where(failed_old, ks_old, np.maximum(ks_old, ds_abs))

    # Mixed-mode criterion, Eq. 35 or BK (energies per Eq. 36 choice).
    g1, g2 = law.mode_energies(kn, ks)
    crit = law.failure_value(g1, g2)
    failed = failed_old | (crit >= 1.0) | (kn >= lan.final_opening) | (ks >= las.final_opening)
    newly_failed = failed & ~failed_old

    # Secants of the intact law, Eqs. 33/34.
    kn_sec = lan.secant(kn)
    ks_sec = las.secant(ks)
    kc = law.effective_compression_stiffness
    compressed = dn < 0.0
    k_comp_failed = kc if law.compression_after_failure else 0.0
    normal_secant = np.where(
        failed,
        np.where(compressed, k_comp_failed, 0.0),
        np.where(compressed, kc, kn_sec),
    )
    shear_secant = np.where(failed, 0.0, ks_sec)
    tn = normal_secant * dn
    ts = shear_secant * ds

    # Consistent tangent: softening slope when loading on the softening branch.
    load_n = (
        ~failed & (dn >= kn_old) & (dn > lan.onset_opening) & (dn < lan.final_opening)
    )
    load_s = (
        ~failed & (ds_abs >= ks_old) & (ds_abs > las.onset_opening) & (ds_abs < las.final_opening)
    )
    normal_tangent = np.where(load_n, lan.softening_slope, normal_secant)
    shear_tangent = np.where(load_s, las.softening_slope, shear_secant)

    # Damage for output.
    dmg_n = np.where(failed, 1.0, 1.0 - kn_sec / lan.stiffness)
    dmg_s = np.where(failed, 1.0, 1.0 - ks_sec / las.stiffness)
    damage = np.maximum(dmg_n, dmg_s)

    # Energy dissipated by springs failing now: the work done on them up to the point of
    # the opening path where they fail (see _work_to_failure).
    old_fe = state.failure_energy if state.failure_energy is not None else np.zeros(n)
    failure_energy = old_fe.copy()
    if book_failures and np.any(newly_failed):
        failure_energy[newly_failed] = _work_to_failure(law, state, dn, ds, newly_failed)

    response = CohesiveResponse(
        normal_traction=tn,
        shear_traction=ts,
        normal_secant=normal_secant,
        shear_secant=shear_secant,
        normal_tangent=normal_tangent,
        shear_tangent=shear_tangent,
        damage=damage,
        G_I=g1,
        G_II=g2,
        criterion_value=crit,
        newly_failed=newly_failed,
        normal_damage=dmg_n,
        shear_damage=dmg_s,
        normal_shear_tangent=np.zeros(n),
        shear_normal_tangent=np.zeros(n),
    )
    trial = CohesiveState.trusted(
        kappa_normal=kn, kappa_shear=ks, failed=failed, failure_energy=failure_energy,
        normal_opening=dn.copy(), shear_opening=ds.copy(), damage=np.zeros(n),
        dissipated=np.zeros(n),
    )
    return response, trial


def book_failures(law: MixedModeLaw, state: CohesiveState, trial: CohesiveState) -> CohesiveState:
    """``trial`` with the failure energy of every spring that failed since ``state``.

    For trials made with ``evaluate_cohesive(..., book_failures=False)``: the opening path
    runs from ``state``'s openings to ``trial``'s.
    """
    rows = trial.failed & ~state.failed
    out = trial.copy()
    if law.coupled:  # the coupled law books its path dissipation as it goes
        return out
    if np.any(rows):
        assert out.failure_energy is not None
        out.failure_energy[rows] = _work_to_failure(
            law, state, trial.normal_opening, trial.shear_opening, rows)
    return out


def _work_to_failure(
    law: MixedModeLaw,
    state: CohesiveState,
    dn: FloatArray,
    ds: FloatArray,
    rows: BoolArray,
) -> FloatArray:
    r"""Work per area done on springs that fail between ``state`` and the openings ``dn, ds``.

    A failed spring carries nothing, so the work done on it stops where it fails. Along
    the straight opening path :math:`\delta(s) = \delta^0 + s(\delta - \delta^0)`,
    :math:`s \in [0, 1]`, from the openings of ``state`` to the new ones, the histories are
    :math:`\kappa(s) = \max(\kappa^0, \langle\delta_n(s)\rangle)` and
    :math:`\max(\kappa^0_s, |\delta_s(s)|)` (a linear function's largest magnitude on an
    interval is at an end), so the failure measure
    :math:`f(s) = \max\big(\text{criterion}, \kappa_n/\delta_{fn}, \kappa_s/\delta_{fs}\big)`
    (the criterion: Eq. 35's :math:`\sum (G/G_c)^p` or BK's :math:`G_T/G_c(\beta)`) grows
    with :math:`s`; the spring fails at :math:`s^*` with :math:`f(s^*) = 1` (found by
    the Illinois method). The work done on it is the intact dissipation plus the elastic energy it
    stores there, :math:`\sum_{modes} [G(\kappa^*) - \frac12 k_{sec}(\kappa^*)
    (\kappa^{*2} - \delta^{*2})]`.

    Evaluating this at the end of the path instead (where an implicit solve leaves a spring
    it has just removed) books the energy of openings the spring never resisted: under mixed
    mode up to :math:`G_{Ic} + G_{IIc}` per area, more than the criterion allows, so the
    dissipation would exceed the energy the structure lost.
    """
    lan, las = law.normal, law.shear
    dn0, ds0 = state.normal_opening[rows], state.shear_opening[rows]
    kn0, ks0 = state.kappa_normal[rows], state.kappa_shear[rows]
    ddn, dds = dn[rows] - dn0, ds[rows] - ds0

    def path(s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        on, os_ = dn0 + s * ddn, ds0 + s * dds
        return np.maximum(kn0, np.maximum(on, 0.0)), np.maximum(ks0, np.abs(os_)), on, os_

    def measure(s: FloatArray) -> FloatArray:
        kn, ks, _, _ = path(s)
        crit = law.failure_value(*law.mode_energies(kn, ks))
        return np.maximum(crit, np.maximum(kn / lan.final_opening, ks / las.final_opening))

    # Illinois (modified regula falsi) on f(s) - 1: monotone, bracketed, a few iterations
    # (a plain bisection to round-off took 60 and was 2 s of the default DCB run)
    lo, hi = np.zeros(dn0.size), np.ones(dn0.size)
    f_lo, f_hi = measure(lo) - 1.0, measure(hi) - 1.0
    hi = np.where(f_lo >= 0.0, 0.0, hi)  # already at failure at the start: s* = 0
    f_hi = np.where(f_lo >= 0.0, 0.0, f_hi)
    side = np.zeros(dn0.size)
    for _ in range(100):
        open_ = (hi - lo > 1e-12) & (f_hi > 1e-13)
        if not np.any(open_):
            break
        denom = np.where(open_, f_hi - f_lo, 1.0)
        s_new = np.where(open_, hi - f_hi * (hi - lo) / denom, hi)
        s_new = np.clip(s_new, lo, hi)
        f_new = measure(s_new) - 1.0
        past = open_ & (f_new >= 0.0)
        short = open_ & ~past
        # halve the kept end's value when the same end is kept twice (Illinois)
        f_lo = np.where(past & (side > 0), 0.5 * f_lo, f_lo)
        f_hi = np.where(short & (side < 0), 0.5 * f_hi, f_hi)
        hi, f_hi = np.where(past, s_new, hi), np.where(past, f_new, f_hi)
        lo, f_lo = np.where(short, s_new, lo), np.where(short, f_new, f_lo)
        side = np.where(past, 1.0, np.where(short, -1.0, side))
    kn, ks, on, os_ = path(hi)
    work = lan.dissipated(kn) + 0.5 * lan.secant(kn) * np.maximum(on, 0.0) ** 2
    work += las.dissipated(ks) + 0.5 * las.secant(ks) * os_**2
    return np.asarray(work, dtype=np.float64)


def dissipated_energy_density(law: MixedModeLaw, state: CohesiveState) -> FloatArray:
    r"""Energy per area dissipated by each spring (N/mm); multiply by its area for N·mm.

    Intact springs: :math:`\sum_{modes} [G(\kappa) - \tfrac12 k_{sec}(\kappa)\kappa^2]`.
    Failed springs: :attr:`CohesiveState.failure_energy`, the total work done on the spring
    up to failure (the elastic energy stored at failure is released and counted as
    dissipated; this is :math:`\sum_{modes} G(\kappa)` when each mode is at its largest
    opening at failure). Always the work measure, whatever the law's
    :class:`EnergyMeasure`.

    Args:
        law: The mixed-mode law.
        state: History of the springs.

    Returns:
        Energy per area (N/mm), shape ``(n,)``.
    """
    fe = state.failure_energy if state.failure_energy is not None else np.zeros(state.size)
    if law.coupled:
        assert state.dissipated is not None
        return np.asarray(np.where(state.failed, fe, state.dissipated), dtype=np.float64)
    intact = law.normal.dissipated(state.kappa_normal) + law.shear.dissipated(state.kappa_shear)
    return np.asarray(np.where(state.failed, fe, intact), dtype=np.float64)


def rank_maximum(law: MixedModeLaw, comm: Any) -> Callable[[float], float] | None:
    """The ``reduce_max`` of :func:`evaluate_cohesive` for ``law`` on ``comm``, or None.

    A collective ``allreduce(MAX)`` on more than one rank when the law needs it (the
    coupled law's energy mode mix); None otherwise, so nothing else pays a collective.
    The caller must evaluate every rank's springs at once.
    """
    if law.mode_mix is not ModeMix.ENERGY or comm is None or comm.size <= 1:
        return None
    import functools

    from mpi4py import MPI

    return functools.partial(comm.allreduce, op=MPI.MAX)


def failure_progress(law: MixedModeLaw, state: CohesiveState) -> FloatArray:
    """How near each spring is to failure at its own history, −1 where it has failed.

    The criterion value (Eq. 35 for the paper's law, the damage for the coupled law) at
    the openings ``state`` was evaluated at: 1 at failure, growing monotonically with the
    opening history. The local arc-length controls of both methods (the CDBBM's snap-back
    trace and the FE reference's opening control) prescribe the opening of the intact
    spring with the largest value.
    """
    assert state.normal_opening is not None and state.shear_opening is not None
    response, _ = evaluate_cohesive(law, state.normal_opening, state.shear_opening, state,
                                    book_failures=False)
    return np.asarray(np.where(state.failed, -1.0, response.criterion_value),
                      dtype=np.float64)


def opening_direction(
    law: MixedModeLaw, normal_opening: float, shear_opening: float
) -> tuple[float, float]:
    r"""Weights ``(w_n, w_s)`` (1/mm) of a spring's normalised opening along its direction.

    With :math:`x_n = \langle\delta_n\rangle/\delta_{n0}`, :math:`x_s = \delta_s/\delta_{s0}`
    (openings in units of the onsets) and the direction :math:`e = x/|x|` (mode I for a
    spring neither open nor sheared), :math:`w = (e_n/\delta_{n0}, e_s/\delta_{s0})`:
    :math:`w_n\delta_n + w_s\delta_s` is :math:`|x|` at these openings and grows with the
    opening along that direction, a linear control of a local arc-length method.
    """
    dn0, ds0 = law.normal.onset_opening, law.shear.onset_opening
    xn, xs = max(float(normal_opening), 0.0) / dn0, float(shear_opening) / ds0
    norm = float(np.hypot(xn, xs))
    en, es = (xn / norm, xs / norm) if norm > 0.0 else (1.0, 0.0)
    return en / dn0, es / ds0
