"""YAML of ROS 2 params files read as rcl_yaml_param_parser reads it (Jazzy), not as YAML 1.1.

ROS's parser (rcl_yaml_param_parser/src/parse.c, ``get_value``) types each plain (unquoted)
scalar itself, in this order: bool if it is one of ``y Y yes Yes YES true True TRUE on On ON``
(or the ``n no false off`` family); integer if C's ``strtol(value, &end, 0)`` takes all of it
without overflow (so ``0x1F`` is 31 and ``017`` is 15); double if ``strtod`` takes all of it
without overflow or underflow (so ``1e9``, ``.5``, ``inf``, ``nan`` and ``0x1p3`` are doubles,
and so are ``.inf``, ``-.inf``, ``.nan``); else a string (``1_000``, ``null``, ``~``, ``1e400``).
Quoted scalars are strings; keys are strings. PyYAML alone would read ``1e9`` as a string and
``~`` as null, so a scenario file would not mean what the nodes read from it.
"""

import math
import re
import sys
from typing import Any

import yaml

__all__ = ['load_params_yaml', 'ros_scalar']

_PLAIN = 'tag:ros2.org,2024:plain-scalar'
_TRUE = {'Y', 'y', 'yes', 'Yes', 'YES', 'true', 'True', 'TRUE', 'on', 'On', 'ON'}
_FALSE = {'N', 'n', 'no', 'No', 'NO', 'false', 'False', 'FALSE', 'off', 'Off', 'OFF'}
_YAML_SPECIAL = {f'{sign}.{word}' for sign in ('', '+', '-') for word in ('inf', 'Inf', 'INF')} | {
    '.nan',
    '.NaN',
    '.NAN',
}
_SPACE = ' \t\n\v\f\r'  # C isspace(): strtol and strtod skip it before the number
_INT = re.compile(r'[+-]?(?:0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)')
_DECIMAL = re.compile(r'[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?')
_HEX_FLOAT = re.compile(
    r'[+-]?0[xX](?:[0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)(?:[pP][+-]?\d+)?'
)
_WORD = re.compile(r'[+-]?(?:inf(?:inity)?|nan(?:\([0-9A-Za-z_]*\))?)', re.IGNORECASE)
_INT64 = (-(2**63), 2**63 - 1)


def _strtol(text: str) -> int | None:
    body = text.lstrip(_SPACE)
    if not _INT.fullmatch(body):
        return None
    sign = -1 if body.startswith('-') else 1
    digits = body.lstrip('+-')
    value = sign * (
        int(digits, 16)
        if digits[:2] in ('0x', '0X')
        else int(digits, 8 if digits[0] == '0' else 10)
    )
    return value if _INT64[0] <= value <= _INT64[1] else None  # ERANGE: not an integer


def _strtod(text: str) -> float | None:
    body = text.lstrip(_SPACE)
    if _WORD.fullmatch(body):
        word = body.lstrip('+-').lower()
        value = math.nan if word.startswith('nan') else math.inf
        return -value if body.startswith('-') else value
    if _HEX_FLOAT.fullmatch(body):
        sign = -1.0 if body.startswith('-') else 1.0
        digits = body.lstrip('+-')
        mantissa = digits[2:].split('p')[0].split('P')[0]
        try:
            value = sign * float.fromhex(digits if 'p' in digits.lower() else digits + 'p0')
        except OverflowError:
            return None
    elif _DECIMAL.fullmatch(body):
        mantissa = body.lower().split('e')[0]
        value = float(body)
    else:
        return None
    if math.isinf(value):
        return None  # overflow: ERANGE
    nonzero = any(c not in '0.+-xX' for c in mantissa)
    if nonzero and abs(value) < sys.float_info.min:
        return None  # underflow: glibc sets ERANGE
    return value


def ros_scalar(text: str) -> bool | int | float | str:
    """The value rcl's parser gives the plain (unquoted) scalar ``text``."""
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    integer = _strtol(text)
    if integer is not None:
        return integer
    if text in _YAML_SPECIAL:
        value = math.nan if 'nan' in text.lower() else math.inf
        return -value if text.startswith('-') else value
    double = _strtod(text)
    return text if double is None else double


class _ParamsLoader(yaml.SafeLoader):
    """SafeLoader with ROS's typing of plain scalars and string keys."""

    def resolve(self, kind: Any, value: Any, implicit: Any) -> Any:
        if kind is yaml.ScalarNode and implicit[0]:
            return _PLAIN
        return super().resolve(kind, value, implicit)  # type: ignore[no-untyped-call]

    def construct_mapping(self, node: Any, deep: bool = False) -> dict[Any, Any]:
        if not isinstance(node, yaml.MappingNode):
            raise yaml.constructor.ConstructorError(
                None, None, f'expected a mapping, found {node.id}', node.start_mark
            )
        self.flatten_mapping(node)
        mapping: dict[Any, Any] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise yaml.constructor.ConstructorError(
                    'while reading a mapping',
                    node.start_mark,
                    'found a key that is not a name',
                    key_node.start_mark,
                )
            mapping[key_node.value] = self.construct_object(value_node, deep=deep)
        return mapping


def _construct_plain(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> Any:
    if node.value == '':
        raise yaml.constructor.ConstructorError(None, None, 'no value', node.start_mark)
    return ros_scalar(node.value)


_ParamsLoader.add_constructor(_PLAIN, _construct_plain)


def load_params_yaml(text: str) -> Any:
    """The document of a params file, scalars typed as ROS types them; raises yaml.YAMLError."""
    return yaml.load(text, Loader=_ParamsLoader)
