"""Track geometry: sinusoidal and measured tracks, random irregularities and their spectra, defects."""
