# The 5 m gauge case of seed 002's figure 6 (30 m/s, response at twice the forcing wavelength) on a
# finer amplitude grid than the study's 1, 2.5, 4, 5, 5.5, 6 mm (left rail): the half car's 2:1
# motion exists in a window of amplitudes between them; above it the subharmonic grows into the
# flange and over it.
# Same vehicle, transient and evaluation as config/studies/true_christiansen.yaml.
# `vmv sweep true_christiansen_fig6`
study:
  name: true_christiansen_fig6
  base: ../cases/true_christiansen_pipeline.yaml
  overrides: {run.speed_m_s: 30.0, comparator.transient_s: 100.0, run.distance_m: 4500.0}
  axes:
    amplitude_m: [0.0025, 0.0028, 0.003, 0.0032, 0.0034, 0.0036, 0.0038, 0.004]
    kind:
      - {label: gauge, track.gauge_wavelength_m: 5.0, track.gauge_amplitude_m: 2*$amplitude_m, track.alignment_amplitude_m: 0.0}
