"""Single wheelsets: linear (lateral and vertical), exact kinematic, and nonlinear on tabulated contact."""
