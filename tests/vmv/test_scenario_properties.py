"""Property tests of the scenario-file boundary: whatever a params file holds, the answer is a
valid scenario or one clear line naming the problem (ScenarioError), never a traceback."""

import json
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vmv import ScenarioError
from vmv.scenario import SCHEMA, Scenario, parse_scenario

CASES = settings(max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
DEFAULTS = Scenario().flat()
NUMERIC = sorted(k for k, s in SCHEMA.items() if s.kind in (int, float))
RANGED = sorted(k for k, s in SCHEMA.items() if s.range is not None)
FLOATS = sorted(k for k, s in SCHEMA.items() if s.kind is float)


def _text(value: Any) -> str:
    """A default value written as a params file writes it."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, str):
        return json.dumps(value)  # a double-quoted YAML string
    if isinstance(value, tuple):
        return json.dumps(list(value))  # a flow sequence, as ROS writes a double array
    return repr(value)


def _file(raw: dict[str, str], complete: bool = False) -> str:
    """A params file of ``raw`` (dotted key -> YAML text), over every default if ``complete``."""
    values = ({k: _text(v) for k, v in DEFAULTS.items()} if complete else {}) | raw
    top = [k for k in values if '.' not in k]
    sections: dict[str, list[str]] = {}
    for key in values:
        if '.' in key:
            section, _, leaf = key.partition('.')
            sections.setdefault(section, []).append(f'      {leaf}: {values[key]}')
    lines = ['/**:', '  ros__parameters:', *(f'    {k}: {values[k]}' for k in top)]
    for section, body in sections.items():
        lines += [f'    {section}:', *body]
    return '\n'.join(lines) + '\n'


def _outcome(text: str) -> str | None:
    """None for a valid scenario, else the error, checked to be one line naming the file."""
    try:
        parse_scenario(text, 'case.yaml', name='case')
    except ScenarioError as error:
        message = str(error)
    else:
        return None
    assert '\n' not in message, message
    assert message.startswith('case.yaml'), message
    return message


def _refused(text: str, key: str) -> None:
    """Refused with a message naming ``key`` (or its section and what the leaf is about)."""
    message = _outcome(text)
    assert message is not None, f'accepted:\n{text}'
    section, _, leaf = key.rpartition('.')
    assert key in message or (section in message and leaf.split('_')[0] in message), message


def test_the_default_file_is_valid() -> None:
    assert parse_scenario(_file({}, complete=True)) == Scenario()


def _wrong_type(kind: type) -> st.SearchStrategy[str]:
    text = st.text(alphabet='abcxyz_', min_size=1, max_size=6).filter(
        lambda s: s not in {'y', 'n'}
    )
    common = st.one_of(
        text.map(json.dumps),  # a quoted string
        st.sampled_from(['[1, 2]', '{a: 1}', '[]', '"1.0"', "'2'"]),
    )
    if kind is tuple:  # a list of doubles: integers in it are doubles, as for a scalar
        return st.one_of(
            text.map(json.dumps), st.sampled_from(['{a: 1}', '[]', '["a"]', '[true]', '1.5'])
        )
    if kind is str:
        return st.one_of(
            common.filter(lambda s: s[0] in '[{'), st.sampled_from(['42', '1.5', 'true'])
        )
    if kind is bool:
        return st.one_of(common, st.sampled_from(['1', '0.0', '"true"']))
    numbers = st.one_of(common, text, st.sampled_from(['true', 'off', 'yes']))
    return st.one_of(numbers, st.sampled_from(['1.5', '-0.25', '1e3'])) if kind is int else numbers


@CASES
@given(st.data())
def test_a_value_of_the_wrong_type_is_refused_naming_its_key(data: st.DataObject) -> None:
    key = data.draw(st.sampled_from(sorted(SCHEMA)))
    raw = data.draw(_wrong_type(SCHEMA[key].kind))
    _refused(_file({key: raw}), key)


@CASES
@given(st.data())
def test_a_value_out_of_its_declared_range_is_refused_naming_its_key(
    data: st.DataObject,
) -> None:
    key = data.draw(st.sampled_from(RANGED))
    spec = SCHEMA[key]
    assert spec.range is not None
    low, high = spec.range
    if spec.kind is int:
        value: float = data.draw(
            st.one_of(st.integers(max_value=int(low) - 1), st.integers(min_value=int(high) + 1))
        )
    else:
        value = data.draw(
            st.one_of(
                st.floats(max_value=low, exclude_max=True, allow_infinity=False),
                st.floats(min_value=high, exclude_min=True, allow_infinity=False),
            )
        )
    _refused(_file({key: repr(value)}), key)


@CASES
@given(
    st.sampled_from(FLOATS),
    st.sampled_from(['.nan', '.NaN', 'nan', 'NAN', '.inf', '-.inf', '+.Inf', 'inf', '-Infinity']),
)
def test_a_non_finite_value_is_refused_naming_its_key(key: str, raw: str) -> None:
    _refused(_file({key: raw}), key)


_NAME = st.text(alphabet='abcdefghijklmnopqrstuvwxyz_', min_size=1, max_size=12)


@CASES
@given(
    st.one_of(
        st.builds(
            lambda s, n: f'{s}.{n}',
            st.sampled_from(sorted({k.split('.')[0] for k in SCHEMA if '.' in k})),
            _NAME,
        ),
        _NAME,
    ).filter(lambda key: key not in SCHEMA and key.split('.')[0] not in {'use_sim_time'}),
    st.sampled_from(['1.0', '2', 'true', '"x"']),
)
def test_an_unknown_key_is_refused_naming_it(key: str, raw: str) -> None:
    if '.' not in key and any(k.startswith(f'{key}.') for k in SCHEMA):
        raw = '{x: 1}'  # a known section given as a mapping with an unknown key
        key_named = f'{key}.x'
    else:
        key_named = key
    message = _outcome(_file({key: raw}))
    assert message is not None
    assert key_named in message or key in message


_NOISE = st.sampled_from([*':{}[]-#&*!|>\'"%@`,? \t\n', '\n  ', ': ', '- ', '!!', '&a', '*a'])


@CASES
@given(st.data())
def test_broken_yaml_gives_a_scenario_or_one_line(data: st.DataObject) -> None:
    """Cut, deleted, inserted or replaced characters anywhere in a valid file."""
    text = _file({}, complete=True)
    for _ in range(data.draw(st.integers(1, 3))):
        at = data.draw(st.integers(0, len(text)))
        action = data.draw(st.sampled_from(['cut', 'delete', 'insert', 'replace']))
        if action == 'cut':
            text = text[:at]
        elif action == 'delete':
            text = text[:at] + text[at + data.draw(st.integers(1, 20)) :]
        else:
            noise = data.draw(_NOISE)
            skip = 1 if action == 'replace' else 0
            text = text[:at] + noise + text[at + skip :]
    _outcome(text)  # asserts a refusal is one line; anything but ScenarioError fails
