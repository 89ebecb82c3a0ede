# Seed 002's gauge cases on a finer wavelength grid than the paper's 2.5 m, from two starting states
# (0.1 and 4 mm): where the half car's motion changes type along the wavelength, and which motions
# coexist. Left rail 5 mm at 30 m/s and 5.5 mm at 60 m/s, as in the paper's figures 7, 8 and 10.
# The paper's rows that differ in config/studies/true_christiansen.yaml lie next to such a change
# (README, "Seed 002").
# Same vehicle, transients and evaluation as that study. `vmv sweep true_christiansen_bands`
# (results.csv: response.period_ratio, response.kind per task).
study:
  name: true_christiansen_bands
  base: ../cases/true_christiansen_pipeline.yaml
  axes:
    speed:
      - {label: 30, run.speed_m_s: 30.0, comparator.transient_s: 100.0, run.distance_m: 4500.0, track.gauge_amplitude_m: 0.01}
      - {label: 60, run.speed_m_s: 60.0, comparator.transient_s: 100.0, run.distance_m: 7500.0, track.gauge_amplitude_m: 0.011}
    wavelength_m: [4.0, 5.0, 6.0, 7.0, 7.5, 8.0, 9.0, 10.0, 11.0, 12.0, 12.5, 13.0, 14.0, 15.0, 16.0, 17.0, 17.5, 18.0, 19.0, 20.0, 21.0, 22.0, 22.5, 23.0, 24.0, 25.0, 26.0, 27.0, 27.5, 28.0, 29.0, 30.0, 31.0, 32.5, 34.0, 35.0, 36.0, 38.0]
    run.initial_lateral_m: [0.0001, 0.004]
    kind:
      - {label: gauge, track.gauge_wavelength_m: $wavelength_m, track.alignment_amplitude_m: 0.0}
