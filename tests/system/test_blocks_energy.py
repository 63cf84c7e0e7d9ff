# SPDX-License-Identifier: MIT
"""DDA block scenes that went wrong: a drop that gained energy, a block nothing holds.

A block dropped onto a base with the dynamic ratio 1 used to rebound above its start
(a vertex that moved past the contact search distance in one step was never seen, and
the deep penetration found at the next step start pushed it back out), and a chattering
contact frozen as sliding drove the block with its friction; a static block with no
support "completed" with displacements of −1.9e5 mm. docs/contact.md has the numbers.
"""

import math

import pytest

from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.run.guards import ENERGY_GAIN_TOLERANCE
from cdbbm_fx.scene import SceneError, create_scene

pytestmark = pytest.mark.usefixtures("serial_only")

BASE = [0.0, 0.0, 10.0, 2.0]


def _drop(height, **overrides):
    """The 4 × 2 mm block ``height`` [mm] above the base, dynamic ratio 1."""
    scene = create_scene("blocks", overrides={
        "geometry.blocks": [BASE, [3.0, 2.0 + height, 7.0, 4.0 + height]],
        "effects.inertia": True, "solver.dynamic_ratio": 1.0, **overrides})
    return scene, CDBBMModel(scene).run(None)


def test_fast_drop_is_cut_where_it_would_miss_the_contact_and_gains_no_energy():
    # g = 1 mm/ms², Δt = 0.5 ms: the block falls 0.625 mm in the step that reaches the
    # base, beyond the search distance h/4 = 0.25 mm. Before, that step passed 0.125 mm
    # into the base unseen and the next one pushed it back out: it rose 1.0 mm above its
    # start with twice the energy of the fall
    g, height = 1.0, 1.0
    scene, result = _drop(height, **{"loading.gravity": -g, "solver.t_end": 4.5})
    s = result.summary
    assert s["status"] == "completed"
    assert s["contact"]["missed_contact_cuts"] >= 1
    assert s["contact"]["max_penetration"] < s["contact"]["penetration_tolerance"]
    assert max(r["delta_y"] for r in result.history) <= 0.0  # never above its start
    mass = scene.material.density * scene.geometry.thickness * 8.0
    fall = mass * g * height  # the potential energy of the drop [N·mm]
    assert max(r["kinetic_energy"] for r in result.history) <= fall * (1 + 1e-6)
    assert s["energy_created"] <= 1e-3 * s["energy_scale"]


def test_stiff_penalty_drop_cuts_chattering_steps_and_settles():
    # contact.stiffness = 100 E·B: the contacts chatter after the impact. Frozen at once
    # (the quasi-static rule), a frozen contact slid with its first slip direction and its
    # friction pushed the block along: 1.9 N·mm created from a drop of 2e-4 N·mm
    scene, result = _drop(1.0, **{"contact.stiffness": 100.0, "solver.t_end": 30.0})
    s = result.summary
    assert s["status"] == "completed"
    assert s["contact"]["chatter_cuts"] >= 1
    weight = scene.material.density * scene.geometry.thickness * 8.0 * abs(
        scene.loading.gravity)
    assert s["energy_created"] <= 1e-3 * s["energy_scale"]
    assert result.history[-1]["kinetic_energy"] < 1e-3 * weight * 1.0  # at rest
    assert result.history[-1]["load"] == pytest.approx(weight, rel=0.5)  # carries itself


def test_energy_gain_guard_stops_a_run_that_freezes_chattering_contacts():
    # no cut allowed (solver.max_cuts = 0): the chattering contacts are frozen at once,
    # and the guard stops the run at the step whose friction created energy
    _, result = _drop(1.0, **{"contact.stiffness": 100.0, "solver.t_end": 30.0,
                              "solver.max_cuts": 0})
    s = result.summary
    assert s["status"] == "failed"
    assert s["failure"]["check"] == "energy gain"
    message = s["failure"]["message"]
    assert message.startswith(f"step {s['failure']['step']} (t = ")
    assert "solver.dt" in message and "contact.stiffness" in message
    assert s["energy_created"] > ENERGY_GAIN_TOLERANCE * s["energy_scale"]


def test_stack_dropped_with_ratio_one_keeps_its_energy_bounded():
    # two blocks dropped together onto the base (the lower one 0.5 mm above it, the top
    # one resting on it), undamped: what the DDA step creates stays at round-off
    scene = create_scene("blocks", overrides={
        "geometry.blocks": [BASE, [2.0, 2.5, 8.0, 4.5], [3.0, 4.5, 7.0, 6.5]],
        "effects.inertia": True, "solver.dynamic_ratio": 1.0, "solver.t_end": 20.0})
    result = CDBBMModel(scene).run(None)
    s = result.summary
    assert s["status"] == "completed"
    assert s["energy_created"] <= 1e-3 * s["energy_scale"]
    mass = scene.material.density * scene.geometry.thickness * (12.0 + 8.0)
    fall = mass * abs(scene.loading.gravity) * 0.5
    assert max(r["kinetic_energy"] for r in result.history) <= fall * (1 + 1e-6)


def test_floating_block_is_refused_before_any_solve():
    with pytest.raises(SceneError, match=r"geometry.blocks\[1\] = \[3.0, 2.0, 7.0, 4.0\].*"
                       r"free translation x and translation y and rotation.*"
                       r"contact.boundary = false.*effects.inertia = true"):
        CDBBMModel(create_scene("blocks", overrides={"contact.boundary": False}))


def test_block_above_a_gap_and_frictionless_block_are_refused_statically():
    with pytest.raises(SceneError, match=r"geometry.blocks\[1\].*free translation x and "
                       "translation y and rotation"):
        CDBBMModel(create_scene("blocks", overrides={
            "geometry.blocks": [BASE, [3.0, 3.0, 7.0, 5.0]]}))
    with pytest.raises(SceneError, match=r"free translation x \(.*friction_angle"):
        CDBBMModel(create_scene("blocks", overrides={"contact.friction_angle": 0.0}))


def test_floating_block_runs_dynamically():
    # inertia holds it: the same scene falls freely under gravity, ½ g t²
    scene = create_scene("blocks", overrides={"contact.boundary": False,
                                              "effects.inertia": True, "solver.t_end": 2.0})
    result = CDBBMModel(scene).run(None)
    t = result.history[-1]["time"]
    assert result.summary["status"] == "completed"
    assert result.history[-1]["delta_y"] == pytest.approx(
        0.5 * scene.loading.gravity * t * t, rel=1e-6)


def test_singular_system_fails_at_the_solve_when_the_scene_check_is_bypassed(monkeypatch):
    # the backstop: MUMPS's null-pivot detection turns the LU of the floating block
    # (three rigid motions, three null pivots) into a failed step, not −1.9e5 mm
    monkeypatch.setattr(CDBBMModel, "_check_supports", lambda self: None)
    result = CDBBMModel(create_scene("blocks", overrides={"contact.boundary": False})).run(None)
    s = result.summary
    assert s["status"] == "failed"
    assert s["failure"]["check"] == "singular system"
    assert "3 null pivot(s)" in s["failure"]["message"]
    assert not result.history


def test_supported_stack_runs_statically():
    scene = create_scene("blocks", overrides={
        "geometry.blocks": [BASE, [2.0, 2.0, 8.0, 4.0], [3.0, 4.0, 7.0, 6.0]]})
    result = CDBBMModel(scene).run(None)
    weight = scene.material.density * scene.geometry.thickness * (12.0 + 8.0) * abs(
        scene.loading.gravity)
    assert result.summary["status"] == "completed"
    assert result.history[-1]["load"] == pytest.approx(weight + 8.0 / 20.0 * weight, rel=1e-6)
    assert math.isfinite(result.history[-1]["delta_y"])
