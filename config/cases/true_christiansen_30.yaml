# Seed 002 (True & Christiansen): half car on a Cooperrider bogie at 30 m/s, below the critical
# speed. DYTSI parameters (REFERENCE.md §4) on DTU's RSGEO 1:40 contact table
# (data/dtu-rsgeo/, shipped with vmv). The base track is the centreline case of Fig. 4 (10 m,
# 2.5 mm); the gauge case is Fig. 6: 5 m wavelength, left rail at 3 mm (with 5 mm, as in Fig. 7(a),
# the response of this model grows into flange contact and a wheel lifts at s ≈ 488 m).
# `vmv stability config/cases/true_christiansen_30.yaml --json`
# `vmv half-car true_christiansen_30 --json`; the gauge case (as in the study):
# `vmv half-car true_christiansen_30 --set track.alignment_amplitude_m=0 --set track.gauge_wavelength_m=5 --set track.gauge_amplitude_m=0.006 --json`
/**:
  ros__parameters:
    scenario: true_christiansen_30
    vehicle_model: half_car
    half_car_contact_table: ../../data/dtu-rsgeo/RSGEO_1o40.dat
    run:
      speed_m_s: 30.0
      distance_m: 3000.0
      spacing_m: 0.25
    half_car:
      creep_law: shen_hedrick_elkins
      friction_coefficient: 0.15
      shear_modulus_pa: 1.43836e11  # DYTSI's G = 2.1e11/(2(1-0.27)), the seed authors' code
    track:
      alignment_wavelength_m: 10.0
      alignment_amplitude_m: 0.0025
      gauge_amplitude_m: 0.0
      level_amplitude_m: 0.0
      run_in_m: 40.0
    stability:
      scan_first_m_s: 10.0
      scan_last_m_s: 250.0
      scan_count: 25
      ramp_m_s2: -0.5
