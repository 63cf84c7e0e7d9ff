# SPDX-License-Identifier: MIT
"""A user's own gmsh mesh and physical groups, read through dolfinx.io.gmsh."""

import numpy as np
import pytest

from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.scene import SceneError, create_scene

gmsh = pytest.importorskip("gmsh")


def _write_beam_msh(path, *, quads=True, tags=True, nx=120, ny=8):
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("beam")
        s = gmsh.model.occ.addRectangle(0.0, -0.5, 0.0, 30.0, 1.0)
        gmsh.model.occ.synchronize()
        curves = [c for _, c in gmsh.model.getBoundary([(2, s)], oriented=False)]
        left = right = None
        for c in curves:
            x = gmsh.model.occ.getCenterOfMass(1, c)[0]
            horizontal = abs(gmsh.model.occ.getMass(1, c) - 30.0) < 1e-9
            gmsh.model.mesh.setTransfiniteCurve(c, (nx if horizontal else ny) + 1)
            if not horizontal:
                left, right = (c, right) if x < 15 else (left, c)
        gmsh.model.mesh.setTransfiniteSurface(s)
        if quads:
            gmsh.model.mesh.setRecombine(2, s)
        if tags:
            gmsh.model.addPhysicalGroup(1, [left], 11, name="root")
            gmsh.model.addPhysicalGroup(1, [right], 12, name="tip")
        gmsh.model.addPhysicalGroup(2, [s], 3, name="beam")
        gmsh.model.mesh.generate(2)
        gmsh.write(str(path))
    finally:
        gmsh.finalize()


@pytest.fixture
def beam_msh(tempdir):
    from mpi4py import MPI

    path = tempdir / "beam.msh"
    if MPI.COMM_WORLD.rank == 0:
        _write_beam_msh(path)
    MPI.COMM_WORLD.Barrier()
    return path


@pytest.mark.mpi
def test_user_msh_reproduces_the_builtin_mesh(beam_msh, tempdir):
    toml = tempdir / "beam.toml"
    toml.write_text(
        'case = "cantilever"\n[mesh]\ntype = "file"\nfile = "beam.msh"\n'
        "[regions]\nfixed = 11\nloaded = 12\n"
    ) if __import__("mpi4py.MPI").MPI.COMM_WORLD.rank == 0 else None
    __import__("mpi4py.MPI").MPI.COMM_WORLD.Barrier()
    user = CDBBMModel(create_scene(toml)).run(None)
    builtin = CDBBMModel(create_scene("cantilever")).run(None)
    assert user.summary["sub_blocks"] == builtin.summary["sub_blocks"] == 960
    v_user, v_builtin = user.summary["tip_deflection"], builtin.summary["tip_deflection"]
    # the same sub-blocks and springs in another numbering: equal to solver accuracy
    assert abs(v_user - v_builtin) < 1e-8 * abs(v_builtin), (v_user, v_builtin)
    np.testing.assert_allclose(user.deflection, builtin.deflection, atol=1e-8 * abs(v_builtin))


def test_msh_without_the_named_tags_fails_clearly(tempdir, serial_only):
    path = tempdir / "untagged.msh"
    _write_beam_msh(path, tags=False, nx=20, ny=2)
    # the scene checks the file's physical groups itself, before any mesh is built
    with pytest.raises(SceneError, match=r"has no facet physical groups|regions\.fixed = 1"):
        create_scene("cantilever", {"mesh.type": "file", "mesh.file": str(path)})


def test_msh_with_wrong_tag_names_the_parameter(beam_msh, serial_only):
    with pytest.raises(SceneError, match=r"regions.fixed = 5: no facet .* \[11, 12\]"):
        create_scene("cantilever", {"mesh.type": "file", "mesh.file": str(beam_msh),
                                    "regions.fixed": 5, "regions.loaded": 12})


def test_triangular_user_mesh_runs(tempdir, serial_only):
    path = tempdir / "tri.msh"
    _write_beam_msh(path, quads=False, nx=120, ny=8)
    scene = create_scene("cantilever", {"mesh.type": "file", "mesh.file": str(path),
                                        "regions.fixed": 11, "regions.loaded": 12})
    result = CDBBMModel(scene).run(None)
    assert result.summary["cell_type"] == "triangle"
    exact = -0.360275
    assert abs(result.summary["tip_deflection"] / exact - 1) < 0.05
