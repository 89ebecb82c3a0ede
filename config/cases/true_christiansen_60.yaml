# Seed 002 (True & Christiansen): half car on a Cooperrider bogie at 60 m/s, which the seed places
# above the nonlinear and below the linear critical speed (two attractors). DYTSI parameters
# (REFERENCE.md §4) on DTU's RSGEO 1:40 table. The base track is a 20 m, 3 mm centreline
# (Fig. 9, amplitudes not published); the gauge case is Fig. 10(b): 20 m, left rail 5.5 mm.
# `vmv stability config/cases/true_christiansen_60.yaml --json`
# `vmv half-car true_christiansen_60 --json`; the gauge case (as in the study):
# `vmv half-car true_christiansen_60 --set track.alignment_amplitude_m=0 --set track.gauge_wavelength_m=20 --set track.gauge_amplitude_m=0.011 --json`
/**:
  ros__parameters:
    scenario: true_christiansen_60
    vehicle_model: half_car
    half_car_contact_table: ../../data/dtu-rsgeo/RSGEO_1o40.dat
    run:
      speed_m_s: 60.0
      distance_m: 6000.0
      spacing_m: 0.25
    half_car:
      creep_law: shen_hedrick_elkins
      friction_coefficient: 0.15
      shear_modulus_pa: 1.43836e11  # DYTSI's G = 2.1e11/(2(1-0.27)), the seed authors' code
    track:
      alignment_wavelength_m: 20.0
      alignment_amplitude_m: 0.003
      gauge_amplitude_m: 0.0
      level_amplitude_m: 0.0
      run_in_m: 40.0
    stability:
      scan_first_m_s: 10.0
      scan_last_m_s: 250.0
      scan_count: 25
      ramp_m_s2: -0.5
