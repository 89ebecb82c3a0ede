# Seed 002 (True & Christiansen): half car on a Cooperrider bogie at 60 m/s, which the seed places
# above the nonlinear and below the linear critical speed (two attractors). DYTSI parameters
# (REFERENCE.md §4) on DTU's RSGEO 1:40 table. The base track is a 20 m, 3 mm centreline
# (Fig. 9, amplitudes not published); the gauge variant is Fig. 10(b): 20 m, left rail 5.5 mm.
# `vmv stability config/cases/true_christiansen_60.yaml --json`
/**:
  ros__parameters:
    scenario: true_christiansen_60
    half_car:
      speed_m_s: 60.0
      distance_m: 6000.0
      spacing_m: 0.25
      contact:
        table: rsgeo
        path: ../../data/dtu-rsgeo/RSGEO_1o40.dat
      vehicle:
        creep_law: shen_hedrick_elkins
        friction_coefficient: 0.15
        shear_modulus_pa: 1.43836e11  # DYTSI's G = 2.1e11/(2(1-0.27)), the seed authors' code
      track:
        alignment_wavelength_m: 20.0
        alignment_amplitude_m: 0.003
        gauge_amplitude_m: 0.0
        run_in_m: 40.0
      variants:
        centreline:
          alignment_wavelength_m: 20.0
          alignment_amplitude_m: 0.003
        gauge:
          alignment_amplitude_m: 0.0
          gauge_wavelength_m: 20.0
          gauge_amplitude_m: 0.011
      stability:
        scan_speeds_m_s: [10.0, 250.0, 25]
        ramp_m_s2: -0.5
