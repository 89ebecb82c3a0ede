# DYTSI's shipped Cooperrider case (DYTSI, daniele-bigoni/dytsi on GitHub, input/InputFiles/
# inputTransient-Cooperrider.xml and inputBifurcation-Cooperrider-straight.xml) as the project's
# full car: car body, two Cooperrider bogies, four wheelsets on DTU's RSGEO 1:40 table, DYTSI's
# shear modulus 1.44e11 Pa (the FullCarParams default) and μ = 0.15. Side by side with DYTSI:
# `python bench/full_car.py --compare`; critical speeds: `vmv stability config/cases/dytsi_full_car.yaml`
/**:
  ros__parameters:
    scenario: dytsi_full_car
    vehicle_model: full_car
    half_car_contact_table: ../../data/dtu-rsgeo/RSGEO_1o40.dat
    run:
      speed_m_s: 40.0
      distance_m: 400.0
      spacing_m: 0.25
    full_car:
      creep_law: shen_hedrick_elkins
      friction_coefficient: 0.15
    track:
      alignment_amplitude_m: 0.0
      gauge_amplitude_m: 0.0
      level_amplitude_m: 0.0
    stability:
      scan_first_m_s: 60.0
      scan_last_m_s: 160.0
      scan_count: 11
      ramp_m_s2: -0.5
