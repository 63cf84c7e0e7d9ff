# SPDX-License-Identifier: MIT
"""The FE's MUMPS ordering default (reference_fem.config.apply_lu_defaults)."""

from types import SimpleNamespace

import pytest

from reference_fem.config import MUMPS_ORDERING, apply_lu_defaults


@pytest.fixture
def options():
    from petsc4py import PETSc

    opts = PETSc.Options()
    yield opts
    for name in ("lutest_a_mat_mumps_icntl_7", "lutest_b_mat_mumps_icntl_7",
                 "lutest_c_mat_mumps_icntl_7"):
        opts.delValue(name)


def test_mumps_gets_the_minimum_fill_ordering(options):
    apply_lu_defaults(SimpleNamespace(petsc_prefix="lutest_a_", lu_package="mumps"))
    assert options.getInt("lutest_a_mat_mumps_icntl_7") == MUMPS_ORDERING == 2


def test_an_ordering_the_user_set_is_kept(options):
    options["lutest_b_mat_mumps_icntl_7"] = 5
    apply_lu_defaults(SimpleNamespace(petsc_prefix="lutest_b_", lu_package="mumps"))
    assert options.getInt("lutest_b_mat_mumps_icntl_7") == 5


def test_other_packages_get_no_mumps_option(options):
    apply_lu_defaults(SimpleNamespace(petsc_prefix="lutest_c_", lu_package="superlu_dist"))
    assert not options.hasName("lutest_c_mat_mumps_icntl_7")
