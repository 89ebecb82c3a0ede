"""Every scenario key is described: one line, its unit in brackets, enumerations listed."""

import pytest

import vmv.scenario
from sim_core.half_car import CREEP_LAWS
from sim_core.track.spectra import SPECTRA
from vmv.estimators import streaming_names
from vmv.scenario import SCHEMA
from vmv.scenario_keys import DESCRIPTIONS

#: Unit suffix of a key name -> the bracketed unit its description must name (longest first).
_UNITS = (
    ('_m_per_sqrt_s', '[m/√s]'),
    ('_rad_per_sqrt_s', '[rad/√s]'),
    ('_n_s_per_m', '[N s/m]'),
    ('_n_m_per_rad', '[N m/rad]'),
    ('_n_per_m', '[N/m]'),
    ('_kg_m2', '[kg m²]'),
    ('_m_s2', '[m/s²]'),
    ('_m_s', '[m/s]'),
    ('_rad_s', '[rad/s]'),
    ('_pa', '[Pa]'),
    ('_kg', '[kg]'),
    ('_rad', '[rad]'),
    ('_n', '[N]'),
    ('_m', '[m]'),
    ('_s', '[s]'),
)

#: String keys with a closed set of values, and the values the code accepts.
_ENUMERATIONS = {
    'track_model': ('sinusoidal', 'random'),
    'random_track.spectrum': tuple(SPECTRA),
    'random_track.level': tuple(level for levels in SPECTRA.values() for level in levels),
    'half_car.creep_law': tuple(CREEP_LAWS),
    'full_car.creep_law': tuple(CREEP_LAWS),
    'estimator.method': streaming_names(),
    'kinematic.support': ('tangent', 'roller_rig'),
    'kinematic.profiles': ('toroidal', 'tabulated'),
}


def _unit(name: str) -> str | None:
    leaf = name.rsplit('.', 1)[-1]
    return next((unit for suffix, unit in _UNITS if leaf.endswith(suffix)), None)


def test_every_key_has_a_real_one_line_description() -> None:
    assert len(SCHEMA) >= 172
    for name, spec in SCHEMA.items():
        section, _, leaf = name.rpartition('.')
        text = spec.description
        assert text != f'{section} {leaf}', f'{name}: placeholder description'
        assert text.strip() not in (leaf, name), f'{name}: description only repeats the key'
        assert len(text) >= 25, f'{name}: {text!r} is too short to say what it is'
        assert '\n' not in text, f'{name}: description is not one line'


def test_descriptions_name_the_unit_of_the_key_suffix() -> None:
    checked = 0
    for name, spec in SCHEMA.items():
        unit = _unit(name)
        if unit is not None:
            assert unit in spec.description, f'{name}: {spec.description!r} lacks {unit}'
            checked += 1
    assert checked >= 120  # most keys carry a unit


def test_unit_suffixes_are_matched_longest_first() -> None:
    assert _unit('half_car.secondary_yaw_damping_n_s_per_m') == '[N s/m]'
    assert _unit('sensor.yaw_rate_noise_std_rad_s') == '[rad/s]'
    assert _unit('stability.ramp_m_s2') == '[m/s²]'
    assert _unit('vehicle.wheel_load_n') == '[N]'
    assert _unit('vehicle.conicity') is None


def test_no_description_is_repeated_within_a_section() -> None:
    seen: dict[tuple[str, str], str] = {}
    for name, spec in SCHEMA.items():
        section = name.rpartition('.')[0]
        key = (section, spec.description)
        assert key not in seen, (
            f'{name} and {seen[key]} share the description {spec.description!r}'
        )
        seen[key] = name


def test_enumerations_list_every_allowed_value() -> None:
    for name, values in _ENUMERATIONS.items():
        assert values, name
        for value in values:
            assert value in SCHEMA[name].description, f'{name}: {value!r} not described'


def test_every_description_belongs_to_a_key() -> None:
    assert set(DESCRIPTIONS) == set(SCHEMA) - {'vehicle_model'}  # from the vehicle registry


def test_a_key_without_description_is_refused_at_import(monkeypatch: pytest.MonkeyPatch) -> None:
    partial = {k: v for k, v in DESCRIPTIONS.items() if k != 'sensor.yaw_drift_time_s'}
    monkeypatch.setattr(vmv.scenario, 'DESCRIPTIONS', partial)
    with pytest.raises(KeyError, match=r'sensor\.yaw_drift_time_s has no description'):
        vmv.scenario._schema()
