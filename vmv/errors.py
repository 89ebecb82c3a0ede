"""Errors of the command line and the pipeline; each is a ValueError."""

__all__ = ['PipelineError', 'ScenarioError', 'VehicleStoppedError']


class ScenarioError(ValueError):
    """A scenario file has an unknown key, a wrong type or a non-physical value."""


class PipelineError(RuntimeError):
    """A run could not be completed (a node failed or did not finish)."""


class VehicleStoppedError(PipelineError):
    """The vehicle stopped (derailed, climbed, lifted a wheel) before its run could be scored."""
