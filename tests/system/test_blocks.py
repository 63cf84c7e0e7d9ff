"""DDA contact on small block stacks (issue #4): resting, pressing, sliding and sticking."""

import math

import pytest

from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.scene import create_scene

pytestmark = pytest.mark.usefixtures("serial_only")

G = 9.81e-3  # mm/ms²


def _run(**overrides):
    scene = create_scene("blocks", overrides=overrides)
    return scene, CDBBMModel(scene).run(None)


def _weight(scene):
    x0, y0, x1, y1 = scene.geometry.blocks[-1]
    return scene.material.density * scene.geometry.thickness * (x1 - x0) * (y1 - y0) * G


def test_block_resting_on_a_block_carries_its_weight_without_interpenetrating():
    scene, result = _run()
    row = result.history[-1]
    assert result.summary["status"] == "completed"
    assert row["load"] == pytest.approx(_weight(scene), rel=1e-6)
    contact = result.summary["contact"]
    assert contact["max_penetration"] < contact["penetration_tolerance"]
    assert row["contacts_closed"] >= 2
    assert abs(row["delta"]) < 1e-6  # friction (30°) holds it: no sliding


def test_pressing_load_is_carried_by_contact_not_by_overlap():
    press = 1e3  # N, far above the weight
    scene, result = _run(**{"loading.point_loads": [[5.0, 4.0, 0.0, -press]]})
    row = result.history[-1]
    assert row["load"] == pytest.approx(press + _weight(scene), rel=1e-6)
    contact = result.summary["contact"]
    assert 0 < contact["max_penetration"] < contact["penetration_tolerance"]


def _slope(theta_deg, phi_deg, t_end=10.0):
    theta = math.radians(theta_deg)
    return _run(**{
        "effects.inertia": True,
        "loading.gravity_x": G * math.sin(theta),
        "loading.gravity": -G * math.cos(theta),
        "contact.friction_angle": phi_deg,
        "solver.t_end": t_end,
    })


def test_block_slides_down_a_slope_with_the_coulomb_acceleration():
    # a base block with gravity tilted by θ is a slope of angle θ: a = g (sin θ − cos θ tan φ)
    theta, phi = 30.0, 15.0
    scene, result = _slope(theta, phi)
    a = G * (math.sin(math.radians(theta)) - math.cos(math.radians(theta))
             * math.tan(math.radians(phi)))
    for row in result.history[1:]:
        t = row["time"]
        assert row["delta"] == pytest.approx(0.5 * a * t * t, rel=1e-3)
    last = result.history[-1]
    # friction work μ N s with N = m g cos θ
    m_g = _weight(scene)
    s = last["delta"]
    friction = math.tan(math.radians(phi)) * m_g * math.cos(math.radians(theta)) * s
    assert last["friction_dissipation"] == pytest.approx(friction, rel=1e-2)
    assert result.summary["contact"]["max_penetration"] < (
        result.summary["contact"]["penetration_tolerance"])


def test_block_sticks_when_friction_exceeds_the_slope():
    _, result = _slope(20.0, 30.0, t_end=5.0)
    assert max(abs(r["delta"]) for r in result.history) < 1e-6
    assert result.history[-1]["friction_dissipation"] == pytest.approx(0.0, abs=1e-12)
