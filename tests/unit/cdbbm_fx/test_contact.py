"""Contact law (open–close decisions) and vertex–edge detection, without dolfinx."""

import numpy as np
import pytest

from cdbbm_fx.contact.detection import detect_contacts, vertex_locations
from cdbbm_fx.contact.law import LOCKED, OPEN, SLIDING, ContactLaw, next_states
from cdbbm_fx.contact.surface import ContactSurface

FRICTIONAL = ContactLaw(k_normal=100.0, k_shear=100.0, friction=0.5)
FRICTIONLESS = ContactLaw(k_normal=100.0, k_shear=100.0, friction=0.0)


def _states(*values):
    return np.array(values, dtype=np.int8)


def _decide(law, states, gap, shear=None, slip=None, sign=None):
    n = len(states)
    return next_states(
        law, _states(*states), np.zeros(n) if sign is None else np.array(sign, float),
        np.array(gap, float), np.zeros(n) if shear is None else np.array(shear, float),
        np.zeros(n) if slip is None else np.array(slip, float), np.ones(n),
    )


def test_closed_contact_in_tension_opens_and_penetration_closes():
    r = _decide(FRICTIONAL, [LOCKED, SLIDING, OPEN, OPEN], [1e-6, 1e-6, -1e-6, 1e-6])
    assert r.states.tolist() == [OPEN, OPEN, LOCKED, OPEN]
    assert r.changed == 3


def test_frictionless_contacts_close_sliding():
    r = _decide(FRICTIONLESS, [OPEN], [-1e-6])
    assert r.states.tolist() == [SLIDING]


def test_locked_contact_slips_beyond_coulomb_limit_against_its_shear():
    # N = k_n·|g| = 100·0.01 = 1 N, limit μN = 0.5 N
    r = _decide(FRICTIONAL, [LOCKED, LOCKED], [-0.01, -0.01], shear=[0.4, -0.6])
    assert r.states.tolist() == [LOCKED, SLIDING]
    assert r.slip_sign[1] == 1.0  # the spring pulled back (−), so the vertex slips (+)


def test_sliding_contact_relocks_when_its_slip_reverses():
    r = _decide(FRICTIONAL, [SLIDING, SLIDING], [-0.01, -0.01], slip=[-1e-4, 1e-4],
                sign=[1.0, 1.0])
    assert r.states.tolist() == [LOCKED, SLIDING]


def test_settled_states_report_no_change():
    r = _decide(FRICTIONAL, [LOCKED, OPEN, SLIDING], [-0.01, 0.02, -0.01], shear=[0.1, 0, 0],
                slip=[0, 0, 1e-3], sign=[0, 0, 1.0])
    assert r.changed == 0


def _square_sides(x0, y0, size, cell):
    """The four sides of an axis-aligned square sub-block, counter-clockwise."""
    p = np.array([[x0, y0], [x0 + size, y0], [x0 + size, y0 + size], [x0, y0 + size]])
    ends = np.stack([p, np.roll(p, -1, axis=0)], axis=1)
    normals = np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])
    return ends, normals, np.full(4, cell, np.int32)


def _surface(*squares, bonded=()):
    """Sides of square sub-blocks; ``bonded`` lists (cell, side) pairs that are bonded
    interfaces, which are not on the contact surface."""
    ends, normals, cells = (np.concatenate(v) for v in zip(
        *(_square_sides(*sq) for sq in squares), strict=True))
    keep = np.ones(cells.size, bool)
    for cell, side in bonded:
        keep[4 * cell + side] = False
    n = int(keep.sum())
    return ContactSurface(
        cells=cells[keep], ends=ends[keep], normals=normals[keep],
        crack=np.zeros(n, bool), active=np.ones(n, bool),
        interior_rows=np.full(n, -1, np.int64), just_opened=np.zeros(n, bool),
    )


def _detect(surface, centroids, unknowns, search=0.1):
    return detect_contacts(surface, vertex_locations(surface, 1e-9), centroids, unknowns, search)


def test_block_resting_on_a_block_gives_vertex_contacts_on_the_shared_line():
    # a 1×1 block at (0.25, 1) on a 2-wide base made of two bonded 1×1 sub-blocks: their
    # top sides meet at (1, 1) on the same surface and must not contact each other
    surf = _surface((0.0, 0.0, 1.0, 0), (1.0, 0.0, 1.0, 1), (0.25, 1.0, 1.0, 2),
                    bonded=((0, 1), (1, 3)))
    centroids = np.array([[0.5, 0.5], [1.5, 0.5], [0.75, 1.5]])
    pairs = _detect(surf, centroids, np.zeros((3, 6)))
    assert pairs.size >= 2
    assert set(pairs.slave_cell.tolist()) | set(pairs.master_cell.tolist()) >= {2}
    touching = {tuple(sorted(p)) for p in zip(pairs.slave_cell, pairs.master_cell, strict=True)}
    assert (0, 1) not in touching  # neighbours on the same surface never contact
    np.testing.assert_allclose(pairs.gap, 0.0, atol=1e-12)
    # every contact acts across the line y = 1 with a vertical normal
    np.testing.assert_allclose(np.abs(pairs.normal[:, 1]), 1.0)
    np.testing.assert_allclose(pairs.slave_point[:, 1], 1.0)


def test_penetration_is_a_negative_gap_and_far_blocks_are_not_paired():
    surf = _surface((0.0, 0.0, 1.0, 0), (0.2, 0.95, 1.0, 1), (5.0, 0.0, 1.0, 2))
    centroids = np.array([[0.5, 0.5], [0.7, 1.45], [5.5, 0.5]])
    pairs = _detect(surf, centroids, np.zeros((3, 6)))
    assert pairs.size > 0 and 2 not in pairs.slave_cell and 2 not in pairs.master_cell
    assert pairs.gap.min() == pytest.approx(-0.05)


def test_contacts_follow_the_current_configuration():
    surf = _surface((0.0, 0.0, 1.0, 0), (0.2, 1.5, 1.0, 1))
    centroids = np.array([[0.5, 0.5], [0.7, 2.0]])
    unknowns = np.zeros((2, 6))
    assert _detect(surf, centroids, unknowns).size == 0  # 0.5 mm apart, search 0.1
    unknowns[1, 1] = -0.48  # the upper block moves down to a 0.02 mm gap
    pairs = _detect(surf, centroids, unknowns)
    assert pairs.size > 0
    np.testing.assert_allclose(pairs.gap, 0.02, atol=1e-12)


def test_one_contact_per_vertex_location():
    # two upper sub-blocks share the vertex (1, 1) above two lower ones sharing (1, 1)
    surf = _surface((0.0, 0.0, 1.0, 0), (1.0, 0.0, 1.0, 1), (0.0, 1.0, 1.0, 2),
                    (1.0, 1.0, 1.0, 3), bonded=((0, 1), (1, 3), (2, 1), (3, 3)))
    centroids = np.array([[0.5, 0.5], [1.5, 0.5], [0.5, 1.5], [1.5, 1.5]])
    pairs = _detect(surf, centroids, np.zeros((4, 6)))
    locations = [tuple(p) for p in np.round(pairs.slave_point, 9)]
    assert len(locations) == len(set(locations))
    assert {(0.0, 1.0), (1.0, 1.0), (2.0, 1.0)} <= set(locations)


def _reorder(surface, order):
    """The same surface with its sides in another order."""
    return ContactSurface(*(getattr(surface, f)[order] for f in (
        "cells", "ends", "normals", "crack", "active", "interior_rows", "just_opened")))


def test_cell_order_picks_the_contact_at_a_shared_vertex_whatever_the_side_order():
    # four sub-blocks around (1, 1), all faces on the surface: four candidates there
    surf = _surface((0.0, 0.0, 1.0, 0), (1.0, 0.0, 1.0, 1), (0.0, 1.0, 1.0, 2),
                    (1.0, 1.0, 1.0, 3), bonded=((0, 1), (1, 3), (2, 1), (3, 3)))
    centroids = np.array([[0.5, 0.5], [1.5, 0.5], [0.5, 1.5], [1.5, 1.5]])
    u = np.zeros((4, 6))
    u[:, 1] = [0.0, 5e-4, -1e-3, -2e-3]  # every candidate penetrates, each vertex's
    # edges at different gaps: only the choice between the candidates is left

    def at_shared_vertex(surface, cell_order):
        pairs = detect_contacts(surface, vertex_locations(surface, 1e-9), centroids, u, 0.1,
                                cell_order=cell_order)
        i = np.flatnonzero(np.all(np.isclose(pairs.slave_point, [1.0, 1.0]), axis=1))
        assert i.size == 1
        return int(pairs.slave_cell[i[0]]), int(pairs.master_cell[i[0]])

    for cell_order, want in ((np.array([0, 1, 2, 3]), (0, 2)),
                             (np.array([3, 2, 0, 1]), (2, 0))):
        first = at_shared_vertex(surf, cell_order)
        assert first == want  # the vertex of the sub-block first in cell_order wins
        reversed_sides = at_shared_vertex(_reorder(surf, np.arange(surf.size)[::-1]),
                                          cell_order)
        assert reversed_sides == first
    # the local side order alone (no cell_order) depends on the numbering
    assert at_shared_vertex(surf, None)[0] == 0
    assert at_shared_vertex(_reorder(surf, np.arange(surf.size)[::-1]), None)[0] == 3
