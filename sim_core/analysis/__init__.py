"""Analysis of simulated motion: oscillation measures and the classification of forced responses."""
