"""ENF (mode II) and MMB (mixed mode) with contact on the crack faces (issue #4)."""

import math

import numpy as np
import pytest

from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.scene import create_scene
from verification.analytic import enf_compliance, enf_critical_load, enf_propagation

COARSE = {"mesh.dx": 0.6, "mesh.dy": 0.25, "loading.steps": 60}


def _run(case, overrides):
    model = CDBBMModel(create_scene(case, overrides=overrides))
    return model, model.run(None)


def _check_contract(result, columns):
    s = result.summary
    assert s["status"] == "completed"
    assert s["steps"] == len(result.history) > 0
    for row in result.history:
        assert all(math.isfinite(float(row[c])) for c in columns)
    contact = s["contact"]
    for key in ("open_close_iterations", "max_penetration", "penetration_tolerance"):
        assert key in contact
    assert contact["max_penetration"] <= contact["penetration_tolerance"]
    assert "step_cuts" in s
    assert "inertia" not in s["terms"]  # quasi-static: no mass matrix


def _enf_reference(scene):
    g = scene.geometry
    kw = dict(L=g.length / 2, h=g.half_height, B=g.thickness, E=scene.material.E)
    return kw, float(enf_critical_load(g.a0, G_IIc=scene.cohesive.G_IIc, **kw))


@pytest.mark.usefixtures("serial_only")
def test_short_enf_run_presses_the_arms_together_behind_the_crack_tip():
    model, result = _run("enf", COARSE)
    _check_contract(result, ("delta", "load", "crack_length", "penetration", "open_close"))
    hist = result.history
    _, peak = _enf_reference(model.scene)
    loads = np.array([r["load"] for r in hist])
    assert loads.max() == pytest.approx(peak, rel=0.10)  # coarse mesh
    assert hist[-1]["crack_length"] > model.scene.geometry.a0 + 3.0  # the crack jumped
    # the arms touch behind the tip (a closed contact on the crack plane at x < a)
    points, forces = model.contact.normal_forces()
    on_plane = np.abs(points[:, 1]) < 1e-9
    assert np.any(on_plane & (points[:, 0] < hist[-1]["crack_length"]) & (forces > 0))
    assert max(r["contacts_closed"] for r in hist) > 0


@pytest.mark.slow
@pytest.mark.usefixtures("serial_only")
def test_enf_follows_the_analytical_branches():
    model, result = _run("enf", {"loading.steps": 120})
    _check_contract(result, ("delta", "load", "crack_length"))
    kw, peak = _enf_reference(model.scene)
    a0 = model.scene.geometry.a0
    D = np.array([r["delta"] for r in result.history])
    P = np.array([r["load"] for r in result.history])
    a = np.array([r["crack_length"] for r in result.history])
    assert P.max() == pytest.approx(peak, rel=0.08)
    # before the peak: the linear branch O-B (Eq. 42)
    pre = (a <= a0) & (P < 0.9 * peak)
    slope = np.polyfit(D[pre], P[pre], 1)[0]
    assert slope * float(enf_compliance(a0, **kw)) == pytest.approx(1.0, rel=0.05)
    for (lo, hi), err in _post_drop_errors(model, result).items():
        assert err.size >= 5
        assert np.abs(err).max() < 0.05, (lo, hi, err)


def _post_drop_errors(model, result):
    """Relative errors of P on the stable branches after the drop, Eqs. 43 (a0 < a ≤ L)
    and 44 (a > L), keyed by the crack-length range. The drop ends when the crack stops
    jumping: the first step after the peak, with the crack past a0, that advances it by at
    most one sub-block."""
    kw, _ = _enf_reference(model.scene)
    a0 = model.scene.geometry.a0
    D = np.array([r["delta"] for r in result.history])
    P = np.array([r["load"] for r in result.history])
    a = np.array([r["crack_length"] for r in result.history])
    a_grid = np.linspace(0.72 * kw["L"], 1.99 * kw["L"], 4000)
    D_ref, P_ref = enf_propagation(a_grid, G_IIc=model.scene.cohesive.G_IIc, **kw)
    jump = int(np.argmax(P))
    steps = np.arange(P.size)
    growth = np.diff(a, prepend=a[0])
    calm = (steps > jump) & (a > a0) & (growth <= model.scene.mesh.dx * (1 + 1e-9))
    arrested = int(np.argmax(calm))
    errors = {}
    for lo, hi in ((a0, kw["L"]), (kw["L"], 2 * kw["L"])):
        sel = (steps > arrested) & (a > lo) & (a <= hi)
        errors[(lo, hi)] = P[sel] / np.interp(D[sel], D_ref, P_ref) - 1.0
    return errors


@pytest.mark.usefixtures("serial_only")
def test_enf_crack_jump_where_the_secant_creeps_is_traced():
    """τc = 200 MPa on the coarse mesh: at the jump the secant relaxation crept (its change
    stayed at 5e-6–8e-6 against 1e-6 for 400 iterations, every halving) and the run failed;
    followed along the path (cdbbm_fx.solve.trace) it completes without the secant."""
    model, result = _run("enf", {**COARSE, "cohesive.tau_c": 200.0})
    _check_contract(result, ("delta", "load", "crack_length"))
    s = result.summary
    assert s["snap_back_traces"] > 0 and s["secant_fallbacks"] == 0
    assert s["energy_bound_ratio"] <= 1.0
    _, peak = _enf_reference(model.scene)
    assert max(r["load"] for r in result.history) == pytest.approx(peak, rel=0.12)
    # a > L at the coarse mesh's accuracy: 0.6 mm springs leave a sawtooth on the branch
    # (measured −6.5…−1.3 % here; τc = 220: −2.1…+3.5 %, τc = 240: +1.8…+8.5 %); the 5 % of
    # issue #4 is checked on the default mesh (test_enf_follows_the_analytical_branches)
    beyond = _post_drop_errors(model, result)[(model.scene.geometry.length / 2,
                                                model.scene.geometry.length)]
    assert beyond.size >= 3 and np.abs(beyond).max() < 0.08, beyond


@pytest.mark.usefixtures("serial_only")
def test_short_mmb_run_reports_the_lever_and_the_mouth_opening():
    model, result = _run("mmb", {"mesh.dx": 0.5, "mesh.dy": 0.25, "loading.steps": 30,
                                 "loading.max_delta": 0.6})
    _check_contract(result, ("delta", "load", "lever_displacement"))
    g = model.scene.geometry
    L, c = g.length / 2, g.lever_c
    last = result.history[-1]
    # the run ends when the mouth opening (delta) reaches max_delta, and the rigid lever's
    # load point moves as prescribed, V = rate·t (penalty ~1e-8 relative)
    assert result.summary["status"] == "completed"
    assert last["delta"] >= 0.6 * (1 - 1e-5) and result.history[-2]["delta"] < 0.6
    rate = model.scene.loading.rate
    assert last["lever_displacement"] == pytest.approx(rate * last["time"], rel=1e-6)
    # the loads on the beam make P_I/P_II = (3c − L)/(4(c + L)); before the crack grows the
    # mouth opening is the mode-I part: positive and smaller than the lever displacement
    assert 0.0 < last["delta"] < last["lever_displacement"]
    assert last["load"] > 0 and (3 * c - L) > 0


@pytest.mark.mpi
def test_boundary_contact_under_mpi_says_it_is_serial_only():
    from mpi4py import MPI

    if MPI.COMM_WORLD.size == 1:
        pytest.skip("checks the error on more than one rank (run under mpiexec -n 2)")
    with pytest.raises(NotImplementedError, match="one MPI rank only"):
        CDBBMModel(create_scene("enf", overrides={**COARSE, "contact.boundary": True}))


@pytest.mark.mpi
def test_parallel_mmb_with_the_lever_on_two_ranks_matches_serial(cdbbm_parallel_matches_serial):
    """The lever's load points on different ranks, contact on: the serial curve to 1e-6.

    The narrower columns on the crack path (``mesh.fine_dx``) move the partition's cut
    left of mid-span, so the lever couples DOFs of both ranks
    (:class:`cdbbm_fx.terms.control.DisplacementControlTerm`).
    """
    from mpi4py import MPI

    if MPI.COMM_WORLD.size == 1:
        pytest.skip("compares a parallel run with a serial one (run under mpiexec -n 2)")
    scene = create_scene("mmb", {"mesh.dx": 1.0, "mesh.dy": 0.25, "mesh.fine_dx": 0.5,
                                 "loading.steps": 30, "loading.max_delta": 0.3})
    model = CDBBMModel(scene, MPI.COMM_WORLD)
    assert model.parts.control.split and model.contact is not None
    _, serial = cdbbm_parallel_matches_serial(scene, model)
    assert serial[-1]["dissipated_energy"] > 0.0  # the interface softens
    assert max(r["contacts_closed"] for r in serial) > 0  # and the crack faces touch


@pytest.mark.mpi
def test_parallel_enf_with_the_crack_tip_on_the_cut_matches_serial(
        cdbbm_parallel_matches_serial):
    """Crack-face contact in parallel: the serial curve to 1e-6 and the same contacts.

    On 2 ranks the partition cuts the crack path at x = 15.15 mm; at step 46 the crack
    tip reaches that vertex and its contact is the lower sub-block of one rank against
    the upper sub-block of the other, across the crack and the cut (a diagonal pair, the
    faces just opened by a spring the other rank assembles). Before
    :mod:`cdbbm_fx.contact.parallel` each rank kept its own contact there and the loads
    parted by 9e-5 of the peak (measured). The first 48 steps of ``COARSE``.
    """
    scene = create_scene("enf", {**COARSE, "loading.steps": 48, "loading.max_delta": 0.96})
    parallel, serial = cdbbm_parallel_matches_serial(scene)
    for key in ("contacts_closed", "open_close"):
        assert [r[key] for r in parallel] == [r[key] for r in serial], key
    assert serial[-1]["failed_springs"] > 10  # the crack tip passed the cut


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("overrides", [{}, {"effects.inertia": True,
                                            "material.density": 1.6e-3}],
                         ids=["quasi-static", "dynamic"])
def test_parallel_enf_matches_serial(cdbbm_parallel_matches_serial, overrides):
    """The whole ``COARSE`` ENF on 2 ranks, quasi-static and dynamic: the serial curve to
    1e-6 (measured 2e-8 and 2.4e-8; 3.1e-4 when each rank kept its own contact at the
    crack-tip vertex on the cut)."""
    scene = create_scene("enf", overrides={**COARSE, **overrides})
    parallel, serial = cdbbm_parallel_matches_serial(scene)
    assert [r["contacts_closed"] for r in parallel] == [r["contacts_closed"] for r in serial]


@pytest.mark.usefixtures("serial_only")
def test_dcb_builds_no_contact_and_enf_no_inertia():
    dcb = CDBBMModel(create_scene("dcb", overrides={"mesh.dx": 1.0, "mesh.dy": 0.25}))
    assert dcb.contact is None
    assert not any(t.name == "contact" for t in dcb.terms)
    enf = CDBBMModel(create_scene("enf", overrides=COARSE))
    names = [t.name for t in enf.terms]
    assert "contact" in names and "inertia" not in names
    assert not enf.system.has_mass


@pytest.mark.usefixtures("serial_only")
def test_dynamic_enf_passes_the_crack_jump_with_contact():
    model, result = _run("enf", {**COARSE, "effects.inertia": True, "material.density": 1.6e-3})
    assert result.summary["status"] == "completed"
    hist = result.history
    assert hist[-1]["crack_length"] > model.scene.geometry.a0 + 3.0
    assert all(math.isfinite(r["kinetic_energy"]) for r in hist)
    contact = result.summary["contact"]
    assert contact["max_penetration"] <= contact["penetration_tolerance"]
    assert "inertia" in result.summary["terms"] and "contact" in result.summary["terms"]
    _, peak = _enf_reference(model.scene)
    assert max(r["load"] for r in hist) == pytest.approx(peak, rel=0.10)


@pytest.mark.usefixtures("serial_only")
def test_enf_with_friction_completes_and_reports_frozen_contacts():
    # faces at g ≈ 0 behind a moving tip flip open/locked; the guard freezes them
    _, result = _run("enf", {**COARSE, "contact.friction_angle": 30.0})
    s = result.summary
    assert s["status"] == "completed"
    contact = s["contact"]
    assert contact["friction_dissipation"] > 0.0
    assert {"frozen_contacts", "max_frozen_tension"} <= set(contact)
    assert contact["max_penetration"] <= contact["penetration_tolerance"]
    # friction on the pressed faces raises the load above the frictionless run
    assert s["peak_load"] > _run("enf", COARSE)[1].summary["peak_load"]


@pytest.mark.mpi
def test_crack_path_band_mesh_on_every_rank():
    """mesh.fine_dx: the columns of the band, whatever the partition (node-wise mapping)."""
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    scene = create_scene("enf", overrides={"mesh.dx": 0.6, "mesh.dy": 0.25,
                                           "mesh.fine_dx": 0.15, "mesh.fine_to": 12.0})
    model = CDBBMModel(scene, comm)
    lines = scene.setup.x_lines
    msh = model.mesh_data.msh
    cells = msh.topology.index_map(2).size_local
    assert comm.allreduce(cells) == (lines.size - 1) * 8
    x = msh.geometry.x[:, 0]
    assert np.max(np.min(np.abs(x[:, None] - lines[None, :]), axis=1)) < 1e-12
    # the cohesive springs are as many as the band and the coarse columns beyond a0
    springs = comm.allreduce(model.cohesive.springs.size)
    assert springs == int(np.count_nonzero(0.5 * (lines[1:] + lines[:-1]) > 9.0))


@pytest.mark.usefixtures("serial_only")
def test_coupled_law_is_the_bilinear_law_in_mode_i_and_smooths_the_mmb():
    """cohesive.mixed_mode = coupled: the DCB (mode I) curve of the paper's law, and an MMB
    whose springs fail with no traction left (Newton, not the secant fallback)."""
    coarse = {"mesh.dx": 0.5, "mesh.dy": 0.25, "loading.steps": 30}
    _, paper = _run("dcb", coarse)
    _, coupled = _run("dcb", {**coarse, "cohesive.mixed_mode": "coupled"})
    p0 = np.array([r["load"] for r in paper.history])
    p1 = np.array([r["load"] for r in coupled.history])
    assert coupled.summary["status"] == "completed"
    np.testing.assert_allclose(p1, p0, rtol=2e-2, atol=1e-3 * p0.max())
    over = {"mesh.dx": 0.5, "mesh.dy": 0.25, "loading.steps": 60,
            "cohesive.sigma_c": 220.0, "cohesive.tau_c": 220.0, "cohesive.mixed_mode": "coupled"}
    model, mmb = _run("mmb", over)
    s = mmb.summary
    assert s["status"] == "completed"
    assert s["nonlinear_iterations"] <= 12 * s["steps"]
    # the springs fail open (mode I share): their crack-face contacts start open, so once
    # the pre-crack faces have settled (steps 1-2) no step needs a second open–close round
    # (starting them sliding, module 4, pulled the faces shut: 2-3 rounds a failure)
    rounds = [(r["step"], r["open_close"]) for r in mmb.history[2:] if r["open_close"] != 1]
    assert not rounds
    assert s["energy_bound_ratio"] <= 1.0  # the balance within its trapezoidal bound
    # (the failure energies are 1.37-1.55 G_c here: above the proportional-path √2 G_c of
    # the criterion, since the mixity of a spring changes while it softens)
    assert model.cohesive.state.failed.sum() > 0
