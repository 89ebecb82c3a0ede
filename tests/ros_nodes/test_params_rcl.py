"""The nodes' --params-file parser (rcl_yaml_param_parser, C) and vmv's agree on every scalar."""

import math
import random
from pathlib import Path

import pytest
import yaml

rclpy = pytest.importorskip('rclpy')
from rclpy.context import Context  # noqa: E402
from rclpy.node import Node  # noqa: E402

from vmv.params_yaml import load_params_yaml  # noqa: E402

pytestmark = pytest.mark.ros

EDGES = [
    '1e9', '1E9', '240', '-7', '+5', '0', '-0', '0x1F', '0X1f', '017', '08', '0x', '1_000',
    '1.', '.5', '-.5', '1e', '1e+3', '1.5e-3', '.e3', 'inf', '-inf', 'Infinity', 'nan', 'NaN',
    '.inf', '-.Inf', '+.INF', '.nan', '.NaN', '.Nan', '0x1p3', '0x.8p1', '0x1.8', '1e400',
    '1e-400', '4.9e-324', '2.2250738585072014e-308', '9223372036854775807',
    '9223372036854775808', '-9223372036854775808', '-9223372036854775809', 'yes', 'Yes', 'YES',
    'y', 'Y', 'n', 'no', 'on', 'Off', 'true', 'False', 'TRUE', 'tRUE', 'null', 'Null', 'abc',
    'nan(1)', 'infinit', 'inf1', '1.2.3', '0b101', '0o17', '1:30',
]  # fmt: skip
_ALPHABET = '0123456789+-.eExXpPabcdfinINFatyo_'


def _number_like(rng: random.Random) -> str:
    """Sign, digits (decimal, octal-looking or hex), fraction, exponent, and now and then a
    stray character: the forms where strtol, strtod and YAML 1.1 disagree."""
    digits = ''.join(rng.choice('0123456789') for _ in range(rng.randint(0, 22)))
    if rng.random() < 0.2:
        digits = '0x' + ''.join(
            rng.choice('0123456789abcdefABCDEF') for _ in range(rng.randint(0, 4))
        )
    text = rng.choice(['', '', '+', '-']) + digits
    if rng.random() < 0.5:
        text += '.' + ''.join(rng.choice('0123456789') for _ in range(rng.randint(0, 3)))
    if rng.random() < 0.4:
        text += rng.choice('eEpP') + rng.choice(['', '+', '-']) + str(rng.randint(0, 400))
    if rng.random() < 0.1:
        position = rng.randint(0, len(text))
        text = text[:position] + rng.choice('_x.e:') + text[position:]
    return text


def generated_scalars(count: int, seed: int = 16) -> list[str]:
    """Scalars that YAML reads as one plain scalar: number-like ones and short random ones."""
    rng = random.Random(seed)
    out: list[str] = []
    while len(out) < count:
        if rng.random() < 0.7:
            text = _number_like(rng)
        else:
            text = ''.join(rng.choice(_ALPHABET) for _ in range(rng.randint(1, 7)))
        try:
            node = yaml.compose(f'k: {text}').value[0][1]
        except yaml.YAMLError:
            continue
        if isinstance(node, yaml.ScalarNode) and node.style is None and node.value == text:
            out.append(text)
    return out


def _same(a: object, b: object) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return type(a) is type(b) and a == b


def test_scalar_typing_matches_rcl_yaml_param_parser(tmp_path: Path, ros_domain: int) -> None:
    """Differential test: ~1000 scalars through rcl's own parser (the nodes' --params-file)."""
    scalars = EDGES + generated_scalars(1000)
    path = tmp_path / 'scalars.yaml'
    lines = ['/**:', '  ros__parameters:'] + [f'    p{i}: {s}' for i, s in enumerate(scalars)]
    path.write_text('\n'.join(lines) + '\n')
    context = Context()
    rclpy.init(args=['vmv', '--ros-args', '--params-file', str(path)], context=context)
    try:
        node = Node('scalars', context=context)
        try:
            overrides = {name: p.value for name, p in node._parameter_overrides.items()}
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    ours = load_params_yaml(path.read_text())['/**']['ros__parameters']
    wrong = [
        (s, overrides[f'p{i}'], ours[f'p{i}'])
        for i, s in enumerate(scalars)
        if not _same(overrides[f'p{i}'], ours[f'p{i}'])
    ]
    assert wrong == [], wrong[:10]
