# SPDX-License-Identifier: GPL-3.0-or-later
"""geardyn.Case and geardyn.CaseError: keys, values, files, and the program's refusals."""
import math
import os

import pytest

import geardyn


def cli_message(cli, *args):
    """The message the program prints for a refused case (exit 2), less its "geardyn: "."""
    p = cli(*args, check=False)
    assert p.returncode == 2, p.stderr
    line = [l for l in p.stderr.splitlines() if not l.startswith("geardyn: warning:")][0]
    assert line.startswith("geardyn: ")
    return line[len("geardyn: "):]


def test_default_and_keys():
    c = geardyn.Case()
    assert len(c) == len(c.keys()) > 90
    assert "pair.backlash" in c and "pair.nokey" not in c
    assert c["pair.backlash"] == 0.0 and isinstance(c["pair.backlash"], float)
    assert c["gear1.teeth"] == 54 and isinstance(c["gear1.teeth"], int)
    assert c["solver.dt"] == 1e-5
    assert c["mesh.model"] == "potential_energy"
    assert c["load.initial_torque"] == "auto"
    assert c["mesh.fillet_foundation"] is False
    assert geardyn.Case.unit("pair.backlash") == "m"
    assert geardyn.Case.unit("drive.mean_torque") == "N m"


def test_set_get_copy_and_yaml(tmp_path):
    c = geardyn.Case(pair__backlash=2e-6)
    assert c["pair.backlash"] == 2e-6
    c["mesh.fillet_foundation"] = True
    c["mesh.model"] = "constant"
    c["mesh.stiffness"] = 3.3e8
    c["output.every"] = 10
    d = c.copy()
    d["pair.backlash"] = 0.0
    assert c["pair.backlash"] == 2e-6 and d["pair.backlash"] == 0.0
    # the exact double goes in and comes out (the shortest text that reads back to it)
    c["drive.mean_torque"] = 0.1 + 0.2
    assert c["drive.mean_torque"] == 0.1 + 0.2
    path = tmp_path / "case.yaml"
    c.save(path)
    back = geardyn.Case(path)
    assert back.to_dict() == c.to_dict()
    assert back["mesh.stiffness"] == 3.3e8 and back["mesh.fillet_foundation"] is True
    assert c.set("pair.backlash", 1e-6) is c


def test_load_example(example):
    c = geardyn.Case(example("cobem2023-backlash"))
    assert c["pair.backlash"] == 2e-6
    assert c.path == example("cobem2023-backlash")
    assert c.to_dict()["pair"]["backlash"] == 2e-6


def test_set_refused_as_the_program_refuses(cli):
    c = geardyn.Case()
    before = c.to_dict()
    with pytest.raises(geardyn.CaseError) as e:
        c["pair.backlash"] = -2
    assert e.value.key == "pair.backlash" and e.value.line is None
    assert str(e.value) == e.value.message == cli_message(cli, "geometry", "--set",
                                                          "pair.backlash=-2")
    assert c.to_dict() == before, "a refused value leaves the case as it was"
    with pytest.raises(geardyn.CaseError) as e:
        c["pair.nokey"] = 1
    assert e.value.key == "pair.nokey"
    assert e.value.message == cli_message(cli, "geometry", "--set", "pair.nokey=1")
    with pytest.raises(geardyn.CaseError) as e:
        c["mesh.model"] = "bogus"
    assert e.value.message == cli_message(cli, "geometry", "--set", "mesh.model=bogus")
    assert isinstance(e.value, ValueError) and isinstance(e.value, geardyn.GeardynError)
    with pytest.raises(geardyn.CaseError) as e:
        c["gear1.teeth"]  # fine
        c["nosection.key"]
    assert e.value.key == "nosection.key"
    with pytest.raises(TypeError):
        c["pair.backlash"] = [1, 2]


@pytest.mark.parametrize("text, key, line", [
    ("pair:\n  backlash: -1\n", "pair.backlash", 2),
    ("pair:\n  foo: 1\n", "pair.foo", 2),
    ("solver:\n  dt: 1e-5\n  duration: .nan\n", "solver.duration", 3),
    ("gear1:\n  teeth: 3\n", "gear1.teeth", 2),
])
def test_bad_case_file(tmp_path, cli, text, key, line):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(geardyn.CaseError) as e:
        geardyn.Case(path)
    assert e.value.key == key and e.value.line == line
    assert e.value.message == cli_message(cli, "geometry", str(path))


def test_missing_file(tmp_path, cli):
    path = str(tmp_path / "none.yaml")
    with pytest.raises(geardyn.CaseError) as e:
        geardyn.Case(path)
    assert e.value.message == cli_message(cli, "geometry", path)
    assert e.value.code == "GD_EIO"


def test_model_refusal(cli, tmp_path):
    """A value each key takes but the pair does not (the geometry): refused by every call
    before any work, as by the program."""
    c = geardyn.Case()
    c["gear1.teeth"] = 5
    out = str(tmp_path / "never")
    expected = cli_message(cli, "simulate", "--set", "gear1.teeth=5", "-o", out)
    assert not os.path.exists(out)
    for call in (geardyn.simulate, geardyn.geometry, geardyn.stiffness, geardyn.modes):
        with pytest.raises(geardyn.CaseError) as e:
            call(c)
        assert e.value.message == expected
        assert e.value.key == "gear1.bore_radius"
    with pytest.raises(geardyn.CaseError):
        c.validate()
    assert geardyn.Case().validate() is not None
    assert not math.isnan(geardyn.Case()["pair.face_width"])
