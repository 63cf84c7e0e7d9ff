# SPDX-License-Identifier: MIT
r"""MMB with the Benzeggagh–Kenane criterion at three mode ratios on a laminate (issue #15).

**Specimen.** The Alfano & Crisfield (2001) laminate (*Int. J. Numer. Meth. Engng* 50,
1701–1736; the geometry of :data:`verification.laminates.ALFANO_CRISFIELD_DCB`) loaded by
the Reeder–Crews lever of ASTM D6671: span 2L = 100 mm, arms h = 1.5 mm, width
B = 20 mm, pre-crack a0 = 30 mm (a0/L = 0.6, as D6671's 25–34 mm on its 102 mm span), the
ply E1 = 135.3 GPa, E2 = 9.0 GPa, G12 = 5.2 GPa, ν12 = 0.24 in plane strain (the
``material.*`` defaults of the orthotropic model, as in the A–C DCB); the issue's
toughness G_Ic = 0.26, G_IIc = 1.002 N/mm with BK η = 2 and the coupled law
(``cohesive.mixed_mode = coupled``, Camanho & Dávila 2002) with the energy mode mix
(``cohesive.mode_mix = energy``, :mod:`cdbbm_fx.laws.energy_mix`: a spring fails having
dissipated G_c of its own dissipation ratio; see "Measured").

**Strengths.** σc = 57 MPa, Alfano & Crisfield's. The shear strength follows from it by
Turon et al.'s relation between the strengths, stiffnesses and toughnesses of a BK
cohesive law (Turon, Camanho, Costa, Renart 2010, *Compos. Struct.* 92, 1857–1864:
:math:`K_s = K_n (G_{Ic}/G_{IIc})(\tau_c/\sigma_c)^2`, derived there so that the law's
mode mixity is the same at onset and at propagation), with the interface stiffnesses both
methods use by default (Eq. 32: :math:`K_n = E_2/dy`, :math:`K_s = G_{12}/dy`, a ratio
independent of the mesh):

.. math::

    \tau_c = \sigma_c \sqrt{\frac{G_{IIc}}{G_{Ic}}\,\frac{K_s}{K_n}}
           = 57\sqrt{3.854 \cdot 0.578} = 85.06\ \text{MPa}

(:func:`turon_shear_strength`), a rule chosen before any run, not a fit.

**Levers.** ``geometry.lever_c`` from the mode ratio β = G_II/G_T at a0 with the crack-
length corrections of the corrected theory (a + χh in mode I, a + 0.42χh in mode II,
:func:`verification.analytic_ply.mmb_lever_for_mode_ratio`; χ = 1.81 with the plane-strain
moduli): β = 0.2, 0.5, 0.8 give c = 97.996, 41.925, 27.284 mm (:func:`lever_for_mode_ratio`;
``c`` is measured from the mid-span saddle, the specimen's and the theory's definition,
Eq. 49). ``delta`` is the crack-mouth opening at the loaded end in both the runs and
:func:`verification.analytic_ply.mmb_ply_curve`. Each ratio runs to the mouth opening at
which the theory's crack reaches 46.7, 47.2 and 43.3 mm (:data:`MAX_DELTA`: 4.0, 4.0,
2.75 mm), short of the mid-span load point at L = 50 mm.

**Reference.** The corrected BK beam theory (:func:`verification.analytic_ply.mmb_ply_curve`:
Williams' χ for orthotropic arms, Wang–Williams' 0.42χh for mode II, shear); the plain BK
beam theory beside it. Tolerances (issue #15): peak within 3 %, the branch within 5 % (the
sample openings after initiation), the methods within 3 %.

**Cohesive zone.** The softening zone of a delamination is set by the transverse modulus
(Turon et al. 2007, *Eng. Fract. Mech.* 74, 1665: :math:`l_{cz} = M E_2 G_c/\sigma_c^2`,
M = 0.5–1): 0.36–0.72 mm in mode I, 0.62–1.25 mm in mode II (with τc and G_IIc). Runs
put a band of ``mesh.fine_dx`` columns on the crack path a0..L (``mesh.dx = 1`` mm
elsewhere); measured in the CDBBM runs, the springs softening at once on the branch are
1, 2.5 and 5 at fine_dx = 0.5, 0.25, 0.125 mm (β = 0.5; 11 at β = 0.8 and 0.125 mm):
the zone holds several cells at the full profile's 0.125 × 0.125 mm (:data:`FULL`).

**Measured** (the resolved mesh :data:`FULL`: band 0.125 mm, rows 0.125 mm, 160 CDBBM
steps; FE Q2 on the same mesh; CPU seconds of one run on the shared, loaded 2-core machine,
``tools/mmb_bk_run.py``). Errors against the corrected BK theory: the peak, the branch
(every run point after the theory's initiation opening: worst, mean); the run's energy per
crack area (W − U over the crack advance, :func:`dissipated_toughness`) over G_c(β).
Session 10, the energy mode mix (the case's setting):

====  ========  ======  =======  ======  =======  ======  =====
β     theory    method  peak     worst   mean     G/G_c   CPU
====  ========  ======  =======  ======  =======  ======  =====
0.2   47.15 N   CDBBM   −1.22 %  2.38 %  −0.24 %  1.004   42
0.2             FE      −1.36 %  1.76 %  −0.04 %  1.002   73
0.5   148.83 N  CDBBM   −2.53 %  3.74 %  −0.42 %  1.007   30
0.5             FE      −2.52 %  3.05 %  −0.19 %  1.005   72
0.8   287.60 N  CDBBM   −2.95 %  3.93 %  −1.37 %  1.004   22
0.8             FE      −2.69 %  2.52 %  −0.96 %  1.005   120
====  ========  ======  =======  ======  =======  ======  =====

The methods: peaks +0.14 %, −0.01 %, −0.27 % apart (CDBBM over FE), curve distance
0.35 %, 0.30 %, 0.36 % (``tools/mmb_bk_methods.py``). Verdict against the issue (peak
3 %, branch 5 %, methods 3 %): met at every ratio by both methods, β = 0.8's CDBBM peak
with the least margin. The energy per area is G_c(β) within 0.7 %; the peaks' remaining
−1.2…−3 % is the size the traction runs had against the theory with their own energy
(−1.4…−3.1 %), so not the toughness: presumably the cohesive zone the theory leaves out
at initiation (longest in mode II, 0.62–1.25 mm; not measured here).
The CPU column is session 10's; the energy mode mix's law has since run per spring on
floats with the same numbers (``docs/laminates.md``, "Cost of the energy mode mix": the
CDBBM at β = 0.5 52 → 30 s back to back on the loaded machine, identical history).

Session 9, the traction mode mix (``cohesive.mode_mix = traction``, the default), with the
corrected theory also evaluated with the run's energy in place of G_c:

====  ========  ======  =======  ======  =======  ======  ==================  =====
β     theory    method  peak     worst   mean     G/G_c   own-G peak, worst   CPU
====  ========  ======  =======  ======  =======  ======  ==================  =====
0.2   47.15 N   CDBBM   −1.12 %  2.38 %  +0.19 %  1.008   −1.53 %, 2.99 %     27
0.2             FE      −0.97 %  1.75 %  +0.43 %  1.008   −1.36 %, 2.33 %     547
0.5   148.83 N  CDBBM   −5.36 %  6.60 %  −6.05 %  0.929   −1.80 %, 3.20 %     17
0.5             FE      −5.41 %  6.52 %  −6.06 %  0.925   −1.65 %, 2.56 %     573
0.8   287.60 N  CDBBM   −3.73 %  3.92 %  −2.54 %  0.987   −3.08 %, 3.65 %     18
0.8             FE      −3.36 %  3.46 %  −2.37 %  0.986   −2.65 %, 3.34 %     997
====  ========  ======  =======  ======  =======  ======  ==================  =====

(the methods 0.34 %, 0.27 %, 0.32 % apart in curve distance; the FE times of its path
before session 9's Woodbury path, which runs β = 0.5 in 109 s). β = 0.5 missed both
tolerances in both methods alike and did not move with the mesh (band 0.0625 mm: peak
−5.48 %) or the steps (320: −5.36 %). **Why: the traction mode mix's toughness on the
MMB's process-zone path.** A spring ahead of the crack is sheared first and opened last
(its mixity from ≈ 0.97 ahead of the tip to 0.25–0.37 at failure, β = 0.5 globally); the
final opening follows the current mixity, so the spring fails on a mode-I-led toughness
and the energy per crack area was 7.1–7.5 % below G_c(0.5) (the synthetic
shear-then-open path of ``tests/unit/laws/test_coupled_nonproportional.py``: −11 % of G_c
of its work ratio). With the runs' own energy the corrected theory met them (β = 0.5: peak
−1.7 %, branch within 3.2 %): LEFM held with the law's toughness. The energy mode mix
gives each spring G_c of its own dissipation ratio, and the energy per area is G_c(β).

Both methods take ``cohesive.mode_mix`` from the scene (the one law module).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from cdbbm_fx.laws.elastic import ElasticLaw, create_elastic_law
from cdbbm_fx.scene import create_scene

from .analytic import ENF_CHI_FACTOR
from .analytic_ply import (
    bk_fracture_energy,
    mmb_lever_for_mode_ratio,
    mmb_ply_critical_load,
    mmb_ply_curve,
    orthotropic_chi,
    ply_moduli,
)
from .fracture import FractureCase, Variant
from .laminates import ALFANO_CRISFIELD_DCB
from .metrics import Curve, curve_distance
from .runner import case_defaults

__all__ = [
    "MAX_DELTA",
    "MMB_BK",
    "MMB_BK_SPECIMEN",
    "MODE_RATIOS",
    "compare_mmb_bk",
    "dissipated_toughness",
    "lever_for_mode_ratio",
    "mmb_bk_theory",
    "ratio_overrides",
    "turon_shear_strength",
]

Curves = dict[str, tuple[np.ndarray, np.ndarray]]

#: The mode ratios G_II/G_T of the issue.
MODE_RATIOS = (0.2, 0.5, 0.8)

#: Mouth opening [mm] at which each ratio's run ends: the theory's crack at 43–47 mm.
MAX_DELTA = {0.2: 4.0, 0.5: 4.0, 0.8: 2.75}

_SIGMA_C = 57.0  # MPa, Alfano & Crisfield (2001)
_G_IC, _G_IIC, _ETA = 0.26, 1.002, 2.0  # N/mm, issue #15


def turon_shear_strength(law: ElasticLaw, *, sigma_c: float, G_Ic: float, G_IIc: float
                         ) -> float:
    """Turon et al.'s (2010) shear strength [MPa] for the default interface stiffness.

    ``τc = σc·sqrt((G_IIc/G_Ic)(K_s/K_n))`` with ``(K_n, K_s)`` ∝ ``law.interface_moduli()``
    (Eq. 32: E2/dy, G12/dy for the beams), so that ``K_s = K_n (G_Ic/G_IIc)(τc/σc)²``.

    Args:
        law: The ply's elastic law.
        sigma_c: Normal strength [MPa].
        G_Ic: Mode-I fracture energy [N/mm].
        G_IIc: Mode-II fracture energy [N/mm].
    """
    e_n, g = law.interface_moduli()
    return sigma_c * math.sqrt(G_IIc / G_Ic * g / e_n)


def _law(p: dict[str, Any]) -> ElasticLaw:
    """The elastic law of the ``material.*`` entries of ``p`` (checked as a scene's)."""
    material = {k: v for k, v in p.items() if k.startswith("material.")}
    return create_elastic_law(create_scene("mmb", material).material)


def _specimen() -> dict[str, Any]:
    # the laminate of the A–C DCB: its geometry and ply, on the MMB's lever
    base: dict[str, Any] = {k: v for k, v in ALFANO_CRISFIELD_DCB.items()
                            if k.startswith(("geometry.", "material."))}
    base |= {
        "cohesive.G_Ic": _G_IC,
        "cohesive.G_IIc": _G_IIC,
        "cohesive.criterion": "bk",
        "cohesive.bk_eta": _ETA,
        "cohesive.mixed_mode": "coupled",
        "cohesive.mode_mix": "energy",  # BK of each spring's own dissipation (module doc)
        "cohesive.sigma_c": _SIGMA_C,
    }
    law = _law(base)
    base["cohesive.tau_c"] = round(turon_shear_strength(law, sigma_c=_SIGMA_C, G_Ic=_G_IC,
                                                        G_IIc=_G_IIC), 2)
    return base


#: Scene overrides of the laminate MMB on the built-in ``mmb`` case (without the lever).
MMB_BK_SPECIMEN: dict[str, Any] = _specimen()


def _scene_of(p: dict[str, Any]) -> Any:
    """The ``mmb`` scene of parameters ``p`` (the keys of the case only)."""
    keys = case_defaults("mmb")
    return create_scene("mmb", {k: v for k, v in p.items() if k in keys})


def lever_for_mode_ratio(beta: float, overrides: dict[str, Any] | None = None) -> float:
    """``geometry.lever_c`` [mm] giving G_II/G_T = β at a0 in the corrected theory.

    Args:
        beta: Mode ratio, 0 < β < 1.
        overrides: The specimen (default :data:`MMB_BK_SPECIMEN`).
    """
    p = {**case_defaults("mmb"), **(MMB_BK_SPECIMEN if overrides is None else overrides)}
    chi_h = orthotropic_chi(*ply_moduli(_law(p))) * p["geometry.half_height"]
    return mmb_lever_for_mode_ratio(beta, L=0.5 * p["geometry.length"], a=p["geometry.a0"],
                                    shift_I=chi_h, shift_II=ENF_CHI_FACTOR * chi_h)


def _lever_overrides(beta: float) -> dict[str, Any]:
    """The lever of mode ratio β (rounded to 1 µm) and its end opening."""
    return {"geometry.lever_c": round(lever_for_mode_ratio(beta), 3),
            "loading.max_delta": MAX_DELTA[beta]}


def ratio_overrides(beta: float) -> dict[str, Any]:
    """The specimen at mode ratio β: :data:`MMB_BK_SPECIMEN` with its lever and end opening."""
    return {**MMB_BK_SPECIMEN, **_lever_overrides(beta)}


def _curve(p: dict[str, Any], root_rotation: bool) -> tuple[np.ndarray, np.ndarray]:
    s = _scene_of(p)
    g, co = s.geometry, s.cohesive
    e11, e22, g13 = ply_moduli(create_elastic_law(s.material))
    d, load, _ = mmb_ply_curve(
        length=g.length, a0=g.a0, h=g.half_height, B=g.thickness, E11=e11, E22=e22,
        G13=g13, G_Ic=co.G_Ic, G_IIc=co.G_IIc, lever_c=g.lever_c,
        max_delta=1.2 * s.loading.max_delta, criterion=co.criterion, bk_eta=co.bk_eta,
        root_rotation=root_rotation, n=2000)
    return d, load


def mmb_bk_theory(p: dict[str, Any]) -> Curves:
    """The corrected BK beam theory (the reference) and the plain one, ``(Δ, P)`` [mm, N]."""
    return {"corrected BK beam theory (root rotation, shear)": _curve(p, True),
            "beam theory, BK criterion": _curve(p, False)}


def compare_mmb_bk(delta: npt.ArrayLike, load: npt.ArrayLike, overrides: dict[str, Any]
                   ) -> dict[str, float]:
    """Peak and whole-branch errors of a run against the corrected BK beam theory.

    The run is read as displacement control sees it
    (:func:`verification.metrics.displacement_control_view`: the FE's traced snap-backs
    out). The branch is every run point from the theory's initiation opening Δ0 on.

    Returns:
        ``peak``, ``peak_theory`` [N], ``peak_error``, ``branch_from`` (Δ0 [mm]),
        ``branch_max_error`` (largest ``|P/P_theory − 1|`` on the branch),
        ``branch_mean_error`` (signed mean), ``branch_distance`` (relative L1).
    """
    run = Curve.of(delta, load)
    dt, pt = _curve({**case_defaults("mmb"), **overrides}, True)  # the reference only
    d0 = float(dt[int(np.argmax(pt))])
    on = run.delta >= d0
    rel = run.load[on] / np.interp(run.delta[on], dt, pt) - 1.0
    dist = curve_distance(run, Curve.of(dt, pt), lo=d0)
    return {"peak": float(run.load.max()), "peak_theory": float(pt.max()),
            "peak_error": float(run.load.max() / pt.max() - 1.0), "branch_from": d0,
            "branch_max_error": float(np.abs(rel).max()) if rel.size else math.nan,
            "branch_mean_error": float(rel.mean()) if rel.size else math.nan,
            "branch_distance": math.nan if dist is None else dist}


def dissipated_toughness(crack_length: npt.ArrayLike, dissipated: npt.ArrayLike,
                         overrides: dict[str, Any], *, skip: float = 4.0
                         ) -> tuple[float, float]:
    """The run's dissipation per crack area and the BK toughness the theory asks there.

    The slope of the dissipated energy D [N·mm] over the crack length a [mm] (least
    squares over the rows with a0 + ``skip`` ≤ a ≤ a_end − 2 mm: initiation and the end
    left out) divided by B, and the mean of G_c(β(a)) [N/mm] of the corrected theory at
    the same crack lengths (β from :func:`verification.analytic_ply.mmb_ply_critical_load`).

    Returns:
        ``(G_run, G_bk)`` [N/mm].
    """
    a = np.asarray(crack_length, dtype=np.float64)
    energy = np.asarray(dissipated, dtype=np.float64)
    s = _scene_of({**case_defaults("mmb"), **overrides})
    g, co = s.geometry, s.cohesive
    on = (a >= g.a0 + skip) & (a <= a.max() - 2.0)
    if np.unique(a[on]).size < 3:
        raise ValueError("dissipated_toughness: the crack did not grow far enough")
    g_run = float(np.polyfit(a[on], energy[on], 1)[0]) / g.thickness
    e11, e22, g13 = ply_moduli(create_elastic_law(s.material))
    _, beta = mmb_ply_critical_load(
        np.unique(a[on]), c=g.lever_c, L=0.5 * g.length, h=g.half_height, B=g.thickness,
        E11=e11, E22=e22, G13=g13, G_Ic=co.G_Ic, G_IIc=co.G_IIc, criterion=co.criterion,
        bk_eta=co.bk_eta)
    g_bk = float(np.mean(bk_fracture_energy(beta, G_Ic=co.G_Ic, G_IIc=co.G_IIc,
                                            eta=co.bk_eta)))
    return g_run, g_bk


def _mesh(fine_dx: float, dy: float, steps: int | None = None, *, dx: float = 1.0,
          **extra: Any) -> dict[str, Any]:
    """A crack-path band of ``fine_dx`` columns (a0..L), ``dx`` elsewhere, rows dy [mm]."""
    out: dict[str, Any] = {"mesh.dx": dx, "mesh.fine_dx": fine_dx, "mesh.dy": dy, **extra}
    if steps is not None:
        out["loading.steps"] = steps
    return out


#: The resolutions [mm]: quick (coarse: the FE with Q1 elements) and full (resolved).
QUICK = {"cdbbm": _mesh(0.5, 0.5, 40, dx=2.0, **{"solver.snap_back": "relax"}),
         "fem": _mesh(0.25, 0.5, dx=2.0, **{"fem.element": "Q1"})}
FULL = {"cdbbm": _mesh(0.125, 0.125, 160), "fem": _mesh(0.125, 0.125)}

MMB_BK = FractureCase(
    case="mmb",
    title="MMB with the BK criterion at three mode ratios, laminate specimen (issue #15)",
    name="mmb_bk",
    scene=ratio_overrides(0.5),  # the specimen at its middle ratio; variants set the lever
    variants=tuple(Variant(f"beta={b:g}", _lever_overrides(b), ("mmb_bk",))
                   for b in MODE_RATIOS),
    figures={"mmb_bk": "MMB, BK criterion, G_II/G_T = 0.2, 0.5, 0.8 (laminate, A–C ply)"},
    resolution={(profile, m): res for profile, table in (("quick", QUICK), ("full", FULL))
                for m, res in table.items()},
    theory=mmb_bk_theory,
    openings=(1.0, 2.25, 2.5, 2.75, 3.0, 3.5),
    tolerances={"sample": 0.05, "sample_at": {1.0: None}, "peak": 0.03, "methods": 0.03},
    tolerance_source="issue #15: against the corrected BK beam theory, the peak within 3 % "
    "and the branch within 5 % (every sample opening after initiation; the pre-peak sample "
    "at 1 mm is reported only); the methods within 3 % of each other (curve distance)",
    cost_base=_lever_overrides(0.5),
    cost={
        ("quick", "cdbbm"): [_mesh(1.0, 0.5, 40, dx=2.0, **{"solver.snap_back": "relax"}),
                             QUICK["cdbbm"]],
        ("full", "cdbbm"): [_mesh(0.5, 0.25, 120), _mesh(0.25, 0.125, 120), FULL["cdbbm"]],
        ("quick", "fem"): [QUICK["fem"]],
        ("full", "fem"): [_mesh(0.5, 0.25), _mesh(0.25, 0.125), FULL["fem"]],
    },
    delta_label="crack-mouth opening Δ [mm]",
    distance_from=0.0,
    notes=(
        "Alfano & Crisfield's laminate (2L = 100, h = 1.5, B = 20, a0 = 30 mm; E1 = 135.3, "
        "E2 = 9.0, G12 = 5.2 GPa, ν12 = 0.24, plane strain) on the Reeder–Crews lever, "
        "G_Ic = 0.26, G_IIc = 1.002 N/mm, BK η = 2, the coupled law with the energy mode "
        "mix (cohesive.mode_mix = energy); σc = 57 MPa "
        "(Alfano & Crisfield), τc = 85.06 MPa from Turon et al.'s (2010) condition with the "
        "default interface stiffnesses (verification/mmb_bk.py). The lever of each ratio "
        "gives β at a0 in the corrected theory (a + χh, a + 0.42χh).",
    ),
)
