"""Physics core of vmv: track irregularities, vehicle models, sensors. Imports nothing of ours."""

from sim_core.analysis.response import ResponseClass, classify_response, zero_one_test
from sim_core.errors import ParameterError, SimulationError
from sim_core.linear_wheelset import STATE_NAMES, LinearWheelset
from sim_core.nonlinear_wheelset import NonlinearWheelset, NonlinearWheelsetParams
from sim_core.rim.corrugation import (
    SinusoidalCorrugation,
    elastic_wheel_response,
    wheel_centre_path,
)
from sim_core.rim.errors import RimError
from sim_core.rim.moving_load import MovingLoad, solution_region, steady_state_response
from sim_core.rim.params import RimParameters
from sim_core.rim.statics import infinite_beam_deflection_m, rim_deflection_m
from sim_core.rim.waves import critical_phase_velocity_m_s, dispersion
from sim_core.run import RunParams, RunRecord, VehicleHealth, simulate_run, simulate_run_chunks
from sim_core.sensor import AxleSensor
from sim_core.track.sinusoidal import RailGeometry, SinusoidalTrack
from sim_core.vertical_wheelset import VerticalWheelset

__all__ = [
    'STATE_NAMES',
    'AxleSensor',
    'LinearWheelset',
    'MovingLoad',
    'NonlinearWheelset',
    'NonlinearWheelsetParams',
    'ParameterError',
    'RailGeometry',
    'ResponseClass',
    'RimError',
    'RimParameters',
    'RunParams',
    'RunRecord',
    'SimulationError',
    'SinusoidalCorrugation',
    'SinusoidalTrack',
    'VehicleHealth',
    'VerticalWheelset',
    'classify_response',
    'critical_phase_velocity_m_s',
    'dispersion',
    'elastic_wheel_response',
    'infinite_beam_deflection_m',
    'rim_deflection_m',
    'simulate_run',
    'simulate_run_chunks',
    'solution_region',
    'steady_state_response',
    'wheel_centre_path',
    'zero_one_test',
]
