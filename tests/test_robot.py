"""RobotSpec: defaults, validation, TOML round trip."""

import dataclasses

import pytest

from wheeljump import robot
from wheeljump.errors import InputError


def test_default_masses_match_the_paper():
    s = robot.RobotSpec()
    assert s.total_mass == pytest.approx(7.8, abs=1e-12)
    assert s.lifted_mass == pytest.approx(5.6, abs=1e-12)


def test_toml_round_trip(tmp_path):
    s = dataclasses.replace(robot.RobotSpec(), body=robot.Body(mass=6.0))
    p = tmp_path / "r.toml"
    p.write_text(robot.dumps(s))
    assert robot.load(p) == s
    assert robot.load(p).hash() == s.hash() != robot.RobotSpec().hash()


def test_missing_keys_take_defaults(tmp_path):
    p = tmp_path / "r.toml"
    p.write_text("[body]\nmass = 6.0\n")
    s = robot.load(p)
    assert s.body.mass == 6.0 and s.leg == robot.Leg()


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("[body]\nmass = -1\n", "[body] mass must be > 0"),
        ("[body]\nmass = 'heavy'\n", "[body] mass must be a number"),
        ("[leg]\nthigh = 0.2\n", "unknown key [leg] thigh"),
        ("[legs]\n", "unknown section [legs]"),
        ("[leg]\nmin_length = 0.5\n", "[leg] min_length must be in"),
        ("[leg]\nthigh_length = 0.05\ncalf_length = 0.05\n", "[leg] min_length"),
        ("[body\n", "not valid TOML"),
    ],
)
def test_invalid_specs_name_the_key(tmp_path, text, fragment):
    p = tmp_path / "r.toml"
    p.write_text(text)
    with pytest.raises(InputError) as e:
        robot.load(p)
    assert fragment in str(e.value)
    assert "\n" not in str(e.value)
