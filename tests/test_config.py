"""Vehicles and pavements from presets, key=value parameters and TOML files
(dynrough._config, the command line's --vehicle and --pavement)."""
import dataclasses

import pytest

import dynrough as dr
from dynrough import _config


def test_presets_are_the_library_presets():
    assert _config.vehicle("truck").obj == dr.QuarterCar.truck()
    assert _config.vehicle("car").obj == dr.QuarterCar.passenger_car()
    assert _config.vehicle("golden").obj == dr.QuarterCar.golden()
    # the layer table reproduces Pavement.concrete / .asphalt exactly (same arithmetic)
    assert _config.pavement("concrete").obj == dr.Pavement.concrete()
    assert _config.pavement("asphalt").obj == dr.Pavement.asphalt()


def test_vehicle_parameters_and_overrides():
    s = _config.vehicle("ms=4500,mt=500,ks=4e5,cs=1e4,kt=1.75e6,ct=2e3")
    assert s.obj == dr.QuarterCar.truck() and s.preset is None and s.label == "custom vehicle"
    s = _config.vehicle("ms=400, mt=40, ks=2e4, cs=1500, kt=2e5")      # ct defaults to 0
    assert s.obj.ct == 0.0
    s = _config.vehicle("truck,cs=8000")
    assert s.obj == dataclasses.replace(dr.QuarterCar.truck(), cs=8000.0)
    assert s.label == "truck (cs=8000)"


def test_pavement_layer_beam_and_overrides():
    s = _config.pavement("E=5e9,h=0.18,k=4e7,zeta=0.2")
    assert s.obj == dr.Pavement.asphalt()
    assert s.layer == {"E": 5e9, "h": 0.18, "k": 4e7, "zeta": 0.2, "width": 1.0,
                       "density": 2400.0}
    s = _config.pavement("asphalt,zeta=0.1")
    assert s.obj == dr.Pavement.asphalt(damping_ratio=0.1)
    s = _config.pavement("EI=2.43e6,m=432,K=4e7,C=5e4")
    assert (s.obj.EI, s.obj.m, s.obj.K, s.obj.C) == (2.43e6, 432.0, 4e7, 5e4)
    s = _config.pavement("concrete,C=1e5")        # a preset's beam with one value changed
    assert s.obj.C == 1e5 and s.obj.EI == dr.Pavement.concrete().EI


def test_toml_files(tmp_path):
    f = tmp_path / "fleet.toml"
    f.write_text('[vehicle]\nname = "tipper rear axle"\nms = 4500.0\nmt = 500\nks = 4.0e5\n'
                 'cs = 1.0e4\nkt = 1.75e6\nct = 2.0e3\n\n'
                 '[pavement]\npreset = "asphalt"\nzeta = 0.15\n')
    v = _config.vehicle(str(f))
    assert v.obj == dr.QuarterCar.truck() and v.label == "tipper rear axle"
    p = _config.pavement(str(f))
    assert p.obj == dr.Pavement.asphalt(damping_ratio=0.15)
    g = tmp_path / "car.toml"                    # top-level keys, no table
    g.write_text('preset = "car"\ncs = 1200\n')
    assert _config.vehicle(str(g)).obj.cs == 1200.0


@pytest.mark.parametrize("kind, text, match", [
    ("vehicle", "tank", "unknown vehicle preset 'tank'; presets: golden, car, truck"),
    ("vehicle", "mss=3", "unknown vehicle parameter 'mss'"),
    ("vehicle", "ms=4500,mt=500", "missing ks, cs, kt"),
    ("vehicle", "truck,ms=-1", "ms must be in"),
    ("vehicle", "truck,cs=abc", "cs='abc' is not a number"),
    ("vehicle", "truck,cs=nan", "cs must be finite"),
    ("vehicle", "cs=1,truck", "expected key=value after the vehicle preset"),
    ("vehicle", "truck,cs=1,cs=2", "cs is given twice"),
    ("pavement", "E=5e9,h=0.18", "missing k"),
    ("pavement", "E=5e9,h=0.18,k=4e7,EI=1e6", "not both"),
    ("pavement", "gravel", "unknown pavement preset 'gravel'"),
    ("pavement", "asphalt,zeta=-1", "damping_ratio must be in"),
    ("pavement", "EI=1e6,m=400", "a beam needs EI, m and K"),
])
def test_bad_descriptions(kind, text, match):
    fn = _config.vehicle if kind == "vehicle" else _config.pavement
    with pytest.raises(_config.SpecError, match=match.replace("(", r"\(")):
        fn(text)


def test_bad_toml(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("[vehicle\nms = 1\n")
    with pytest.raises(_config.SpecError, match="not valid TOML"):
        _config.vehicle(str(f))
    with pytest.raises(_config.SpecError, match="cannot read"):
        _config.vehicle(str(tmp_path / "missing.toml"))
    g = tmp_path / "only_vehicle.toml"
    g.write_text('[vehicle]\npreset = "truck"\n')
    with pytest.raises(_config.SpecError, match=r"no \[pavement\] table"):
        _config.pavement(str(g))
