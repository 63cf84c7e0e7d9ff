# SPDX-License-Identifier: MIT
"""Petersson's notched beam with the FE reference: a vertical crack line, x = S/2.

Coarse mesh: Q2, 20 mm cells next to the ligament (5 rows on its 100 mm: 11 of the 21
node pairs are cohesive), 100 mm elsewhere, fem.steps = 40: 360 cells, about 2 s.
Checks, with their error models:

* **Completes** to ``loading.max_delta`` with a curve that rises, peaks and softens.
* **Peak bounds.** The load keeps rising after the first pair softens, so the peak is
  above the probe's elastic-limit load; and the cohesive tractions are at most σc, so the
  mid-span moment PS/4 is at most that of σc on the whole ligament about the top fibre,
  :math:`σ_c B (H - a_0)^2/2` (a rigorous upper bound).
* **Energy balance** ``W = U + D`` to the trapezoidal error ``½|ΔPΔV|`` per step (as for
  the DCB), and dissipation at most G_F·B·(H − a0), non-decreasing.
* **The two methods.** The CDBBM on the same mesh lines solves the same cohesive problem
  (Eq. 32 stiffness, the same law); the issue's acceptance is 3 % between their peaks.
  Measured on this mesh: FE 810.9 N, CDBBM 812.3 N (−0.18 %); at the defaults −0.07 %.

The slow tests run the defaults (Q2, 10 mm; about 10 s for the FE, 3 s for the CDBBM) and
the long FE run to δ = 7 mm (about 25 s), where all but the top pair have failed: the top
pair is the hinge the two halves rotate about once the ligament is cut, closed under the
load, so it never dissipates; the missing energy is G_F times its tributary area,
G_F·B·dy/6 (Q2 end vertex), 1.7 % of G_F·B·(H − a0) at dy = 10 mm.
"""

from mpi4py import MPI

import numpy as np
import pytest

from cdbbm_fx.scene import create_scene
from reference_fem.model import FEMModel

COARSE = {"mesh.dx": 100.0, "mesh.dy": 20.0, "mesh.fine_dx": 20.0, "fem.steps": 40}
#: The issue's acceptance between the two methods' peaks.
PEAK_TOL = 0.03


def _arrays(result, *keys):
    return [np.array([row[k] for row in result.history], dtype=float) for k in keys]


def _ligament_bound(scene):
    g, c = scene.geometry, scene.cohesive
    return 2.0 * c.sigma_c * g.thickness * (g.height - g.a0) ** 2 / g.span


@pytest.fixture(scope="module")
def coarse():
    scene = create_scene("tpb", COARSE)
    return scene, FEMModel(scene, MPI.COMM_WORLD).run(None)


@pytest.mark.mpi
def test_completes_with_a_rising_peaking_softening_curve(coarse):
    scene, result = coarse
    s = result.summary
    assert s["status"] == "completed", s["status_detail"]
    assert s["node_pairs"] == 2 * 10 + 1  # Q2 on 10 rows of 20 mm
    assert s["mesh"]["interface_spacing"] == pytest.approx(20.0)
    delta, load, crack = _arrays(result, "delta", "load", "crack_length")
    assert delta[-1] >= scene.loading.max_delta
    k = int(np.argmax(load))
    assert 0 < k < load.size - 1
    assert np.all(np.diff(load[: k + 1]) > 0.0)  # rising to the peak
    assert load[-1] < 0.5 * load[k]  # and softening after it
    assert np.all(np.diff(crack) >= 0.0)
    assert scene.geometry.a0 <= crack[0] and crack[-1] < scene.geometry.height


@pytest.mark.mpi
def test_peak_between_the_elastic_limit_and_the_ligament_bound(coarse):
    scene, result = coarse
    peak = result.summary["peak_load"]
    assert result.summary["elastic_limit_load"] < peak < _ligament_bound(scene)


@pytest.mark.mpi
def test_energy_balance_and_bounded_dissipation(coarse):
    scene, result = coarse
    g = scene.geometry
    work, stored, dissipated, load, delta = _arrays(
        result, "external_work", "elastic_energy", "dissipated_energy", "load", "delta")
    bound = np.cumsum(0.5 * np.abs(np.diff(np.r_[0.0, load]) * np.diff(np.r_[0.0, delta])))
    assert np.all(np.abs(work - stored - dissipated) <= bound + 1e-9 * work.max())
    assert np.all(np.diff(dissipated) >= -1e-9 * dissipated.max())
    full = scene.cohesive.G_Ic * g.thickness * (g.height - g.a0)
    assert 0.0 < dissipated[-1] < full


@pytest.mark.mpi
def test_parallel_run_matches_serial(fem_parallel_matches_serial):
    fem_parallel_matches_serial(create_scene("tpb", COARSE))


@pytest.mark.mpi
def test_cdbbm_parallel_run_matches_serial(cdbbm_parallel_matches_serial):
    """The CDBBM on the same mesh lines on 2 ranks (measured: loads 1.9e-9 of the peak)."""
    scene = create_scene("tpb", {k: v for k, v in COARSE.items() if k.startswith("mesh.")})
    _, serial = cdbbm_parallel_matches_serial(scene)
    assert serial[-1]["failed_springs"] > 0


def _cdbbm_peak(overrides):
    from cdbbm_fx.model import CDBBMModel

    scene = create_scene("tpb", overrides)
    return CDBBMModel(scene, MPI.COMM_SELF).run(None).summary["peak_load"]


def test_peak_matches_the_cdbbm_on_the_same_mesh(coarse, serial_only):
    _, result = coarse
    peak = result.summary["peak_load"]
    ref = _cdbbm_peak({k: v for k, v in COARSE.items() if k.startswith("mesh.")})
    assert peak / ref - 1.0 == pytest.approx(0.0, abs=PEAK_TOL)


@pytest.mark.slow
def test_default_peaks_within_3_percent_and_long_run_dissipation(serial_only):
    scene = create_scene("tpb", {})
    fem = FEMModel(scene, MPI.COMM_SELF).run(None).summary
    assert fem["status"] == "completed"
    assert fem["peak_load"] / _cdbbm_peak({}) - 1.0 == pytest.approx(0.0, abs=PEAK_TOL)
    g = scene.geometry
    full = scene.cohesive.G_Ic * g.thickness * (g.height - g.a0)
    long = create_scene("tpb", {"loading.max_delta": 7.0, "fem.steps": 300})
    s = FEMModel(long, MPI.COMM_SELF).run(None).summary
    assert s["status"] == "completed", s["status_detail"]
    # all but the hinge pair at the top have failed: the missing energy is G_F on its
    # tributary area B·dy/6 (Q2 end vertex), and nothing else
    hinge = scene.cohesive.G_Ic * g.thickness * scene.mesh.dy / 6.0
    assert s["dissipated_energy"] / full - 1.0 == pytest.approx(0.0, abs=PEAK_TOL)
    assert s["dissipated_energy"] <= full - hinge + 1e-6 * full
