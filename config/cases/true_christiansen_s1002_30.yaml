# Seed 002's half car at 30 m/s (true_christiansen_30) on the project's own contact instead
# of DTU's table: new S1002 wheels on 60E1 rails inclined 1:40, built from the profiles (flange
# contact from |y| = 6.2 mm, equivalent conicity 0.36 at 1 mm). The named alternative to the
# seed-002 default: with the same shear modulus (DYTSI's) the linear / nonlinear critical speeds
# are 60.0 / 50.6 m/s (DTU table: 109.6 / 56.2 m/s), so 60 m/s lies at the Hopf point, not between
# the two as in the seed (with the textbook G, 61.6 / 33.1 m/s). `vmv stability true_christiansen_s1002_30 --json`
# `vmv half-car true_christiansen_s1002_30 --json`; the gauge case (as in the study):
# `vmv half-car true_christiansen_s1002_30 --set track.alignment_amplitude_m=0 --set track.gauge_wavelength_m=5 --set track.gauge_amplitude_m=0.006 --json`
/**:
  ros__parameters:
    scenario: true_christiansen_s1002_30
    vehicle_model: half_car
    half_car_contact_table: ''  # S1002 on 60E1 at 1:40, built from the profiles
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
