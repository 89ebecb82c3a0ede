"""Params-file scalars mean what ROS's own parser (rcl_yaml_param_parser) makes of them."""

from pathlib import Path

import pytest

from vmv import ScenarioError, load_scenario
from vmv.params_yaml import load_params_yaml, ros_scalar


def test_scalars_as_ros_reads_them() -> None:
    assert ros_scalar('1e9') == 1e9
    assert type(ros_scalar('240')) is int
    assert ros_scalar('0x1F') == 31
    assert ros_scalar('017') == 15  # strtol base 0: octal
    assert ros_scalar('y') is True  # YAML 1.1 would say 'y'
    assert ros_scalar('null') == 'null'  # no nulls in params files
    assert ros_scalar('1e400') == '1e400'  # strtod overflow: ERANGE, so a string
    assert ros_scalar('9223372036854775808') == 9223372036854775808.0  # past int64: a double
    document = load_params_yaml('a: \'1e9\'\nb: "7"\nyes: 1\n')
    assert document == {'a': '1e9', 'b': '7', 'yes': 1}  # quoted: strings; keys: names


def test_a_scenario_distance_in_exponent_notation_is_a_double(tmp_path: Path) -> None:
    path = tmp_path / 's.yaml'
    path.write_text('/**:\n  ros__parameters:\n    run: {distance_m: 1.2e3, speed_m_s: 3e1}\n')
    scenario = load_scenario(path)
    assert (scenario.run.distance_m, scenario.run.speed_m_s) == (1200.0, 30.0)
    path.write_text('/**:\n  ros__parameters:\n    run: {distance_m: 1e9}\n')
    with pytest.raises(ScenarioError, match=r'run\.distance_m') as error:
        load_scenario(path)
    assert 'str' not in str(error.value)  # a double out of range, not a string
