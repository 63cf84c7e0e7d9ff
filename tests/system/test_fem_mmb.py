# SPDX-License-Identifier: MIT
"""MMB with the FE reference: the lever as an exact constraint, outputs and energy.

Fast tests use a coarse mesh (Q2, dx = 0.5 mm, dy = 0.25 mm, fem.steps = 60, Δ up to
2 mm; a few seconds). The lever is imposed by a Lagrange multiplier: the lever load P and
the lever displacement V are work-conjugate, so the external work ∫P dV must balance
stored plus dissipated energy to the trapezoidal error ``½|ΔPΔV|`` per step.

Known miss (docs/reference_fem.md, measured): with the default σc = τc = 7 MPa the beam
shear stress of the intact ligament, 3V/(4Bh) with V = P_II/2, reaches τc at P ≈ 50 N,
well below the LEFM peak (88 N): the whole ligament softens in shear, and the
linear-elastic curve does not describe the FE (or any cohesive) response.
"""

from mpi4py import MPI

import numpy as np
import pytest

from cdbbm_fx.scene import create_scene
from reference_fem.model import FEMModel
from verification.analytic import mmb_curve

COARSE = {"mesh.dx": 0.5, "mesh.dy": 0.25, "fem.steps": 60, "loading.max_delta": 2.0}


def _arrays(result, *keys):
    return [np.array([row[k] for row in result.history], dtype=float) for k in keys]


@pytest.fixture(scope="module")
def coarse():
    scene = create_scene("mmb", COARSE)
    return scene, FEMModel(scene, MPI.COMM_WORLD).run(None)


@pytest.mark.mpi
def test_completes_with_lever_column_and_crack_growth(coarse):
    scene, result = coarse
    s = result.summary
    assert s["status"] == "completed"
    assert "lever_constraint" in s["terms"]
    row = result.history[-1]
    assert "lever_displacement" in row
    assert row["delta"] >= scene.loading.max_delta
    assert row["crack_length"] > scene.geometry.a0 + 1.0
    # the lever point moves more than the mouth opens (it adds the mid-span deflection)
    lever, delta = _arrays(result, "lever_displacement", "delta")
    assert np.all(lever[:5] > delta[:5])


@pytest.mark.mpi
def test_lever_load_and_displacement_are_work_conjugate(coarse):
    _, result = coarse
    work, stored, dissipated, load, lever = _arrays(
        result, "external_work", "elastic_energy", "dissipated_energy", "load",
        "lever_displacement")
    bound = np.cumsum(0.5 * np.abs(np.diff(np.r_[0.0, load]) * np.diff(np.r_[0.0, lever])))
    assert np.all(np.abs(work - stored - dissipated) <= bound + 1e-9 * work.max())


@pytest.mark.slow
@pytest.mark.xfail(reason="σc = τc = 7 MPa: the ligament softens in shear before the LEFM "
                   "peak; measured FE loads stay below 70 N (LEFM peak 88 N)", strict=False)
def test_peak_within_5_percent_of_the_quadratic_criterion_curve():
    scene = create_scene("mmb", {})
    result = FEMModel(scene, MPI.COMM_WORLD).run(None)
    g, m, c = scene.geometry, scene.material, scene.cohesive
    _, p_an, _ = mmb_curve(length=g.length, a0=g.a0, h=g.half_height, B=g.thickness, E=m.E,
                           G_Ic=c.G_Ic, G_IIc=c.G_IIc, lever_c=g.lever_c,
                           max_delta=scene.loading.max_delta, criterion="quadratic")
    assert result.summary["peak_load"] == pytest.approx(p_an.max(), rel=0.05)
