"""Estimators of lateral rail geometry and the metrics of their failure (numpy/scipy only)."""

from inverse.errors import EstimatorError, MetricsError
from inverse.fir import CentredFir, LowPassDesign, apply_centred
from inverse.kinematic import (
    METHODS,
    EstimatorParams,
    KinematicEstimator,
    TrackEstimate,
    estimate_batch,
)
from inverse.nonlinear import InversionOptions, invert_window
from inverse.nonlinear_verdict import InversionError, InversionResult
from inverse.nonlinear_window import AxleMeasurement

__all__ = [
    'METHODS',
    'AxleMeasurement',
    'CentredFir',
    'EstimatorError',
    'EstimatorParams',
    'InversionError',
    'InversionOptions',
    'InversionResult',
    'KinematicEstimator',
    'LowPassDesign',
    'MetricsError',
    'TrackEstimate',
    'apply_centred',
    'estimate_batch',
    'invert_window',
]
