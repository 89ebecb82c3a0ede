"""Time integration shared by the vehicles: exact discretisation of linear time-invariant models."""
