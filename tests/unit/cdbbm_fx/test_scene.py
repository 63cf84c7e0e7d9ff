# SPDX-License-Identifier: MIT
"""Scenes: defaults, overrides, TOML files and validation messages."""

import warnings

import pytest

from cdbbm_fx.params import Material, ParameterError, ParameterWarning
from cdbbm_fx.scene import CASES, SceneError, create_scene, parse_overrides


def test_builtin_defaults_follow_the_paper():
    s = create_scene("cantilever")
    assert (s.geometry.length, s.geometry.height, s.material.E, s.material.nu) == (
        30.0, 1.0, 3.0e5, 0.3,
    )
    d = create_scene("dcb")
    assert (d.geometry.length, d.geometry.thickness, d.geometry.a0) == (30.0, 10.0, 9.0)
    assert (d.material.E, d.cohesive.sigma_c, d.cohesive.G_Ic) == (1.26e5, 70.0, 0.26)
    assert d.effects.cohesive and not d.effects.contact
    assert create_scene("enf").effects.contact


def test_overrides_are_typed_and_applied():
    s = create_scene("cantilever", ["material.E=70000", "bonding.layout=vertex",
                                    "effects.inertia=true", "mesh.dx=0.5"])
    assert s.material.E == 70000.0 and isinstance(s.material.E, float)
    assert s.bonding.layout == "vertex" and s.effects.inertia is True
    assert s.parameters()["mesh.dx"] == 0.5
    assert parse_overrides(["loading.point_loads=[[1, 0, 0, -1]]"]) == {
        "loading.point_loads": [[1, 0, 0, -1]]
    }


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("material.E=-1", "material.E = -1 is out of range: allowed 0 < E [MPa]"),
        ("material.nu=0.6", "material.nu = 0.6 is out of range: allowed 0 ≤ nu < 0.5"),
        ("material.nu=0.5", "allowed 0 ≤ nu < 0.5"),
        ("nosuch.key=1", "unknown parameter 'nosuch.key'"),
        ("material.EE=1", "did you mean 'material.E'?"),
        ("bonding.layout=vertx", "did you mean 'vertex'?"),
        ("mesh.dx=abc", "mesh.dx = 'abc' must be a number [mm]"),
        ("effects.inertia=1", "effects.inertia = 1 must be true or false"),
        ("geometry.a0=3", "unknown parameter 'geometry.a0' for case cantilever"),
        ("mesh.dx=40", "mesh.dx = 40 is larger than the specimen length 30"),
        ("output.every=1.5", "output.every = 1.5 must be a whole number"),
        ("material.E=nan", "material.E = nan must be finite"),
    ],
)
def test_bad_overrides_name_the_field(override, message):
    with pytest.raises(SceneError) as err:
        create_scene("cantilever", [override])
    assert message in str(err.value)


def test_unknown_case_suggests():
    with pytest.raises(SceneError, match="did you mean 'cantilever'"):
        create_scene("cantilevr")


def test_units_off_by_1000_warn():
    with pytest.warns(ParameterWarning, match="material.E = 3e\\+08 MPa is outside"):
        create_scene("cantilever", ["material.E=3e8"])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        create_scene("cantilever")


def test_python_api_validates_too():
    with pytest.raises(ParameterError, match=r"material\.nu = -0\.1 is out of range"):
        Material(nu=-0.1)


def test_scene_toml(tmp_path):
    f = tmp_path / "beam.toml"
    f.write_text('case = "cantilever"\n[material]\nE = 2.1e5\n[mesh]\ndx = 0.5\n')
    s = create_scene(f, ["mesh.dy=0.25"])
    assert (s.material.E, s.mesh.dx, s.mesh.dy) == (2.1e5, 0.5, 0.25)
    assert s.source == str(f)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('case = "cantilever"\n[material\nE = 1\n', "TOML syntax error"),
        ('case = "cantilever"\n[material]\nE = -5\n', "material.E = -5 is out of range"),
        ('case = "cantilever"\n[materal]\nE = 5\n', "unknown parameter 'materal.E'"),
        ('[material]\nE = 5\n', 'needs a top-level case = "<name>"'),
        ('case = "cantilever"\nE = 5\n', "top-level key 'E' is not a parameter table"),
        ('case = "cantilever"\n[mesh]\ntype = "file"\nfile = "none.msh"\n', "no such file"),
    ],
)
def test_bad_toml_files(tmp_path, text, message):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(SceneError) as err:
        create_scene(f)
    assert message in str(err.value)
    assert str(f) in str(err.value)


def test_toml_syntax_error_has_line_number(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('case = "cantilever"\n\n[material\nE = 1\n')
    with pytest.raises(SceneError, match=r"line 3"):
        create_scene(f)


def test_every_parameter_has_unit_and_doc():
    for name, case in CASES.items():
        for key in case.all_keys():
            section, _field = key.split(".")
            info = {**getattr(create_scene(name), section).describe()}[key]
            assert info["unit"] and info["doc"], key
