"""Wheel-rim dynamics and rail corrugation (seed 001): parameters, statics, waves, moving loads."""
