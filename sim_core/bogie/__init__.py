"""Cooperrider-bogie vehicles: the half car of seed 002 and DYTSI's full car, their shared
parameters, compiled runs, linearisation and critical speeds."""
