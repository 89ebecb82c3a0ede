# DYTSI's shipped Cooperrider case (DYTSI, daniele-bigoni/dytsi on GitHub, input/InputFiles/
# inputTransient-Cooperrider.xml and inputBifurcation-Cooperrider-straight.xml) as the project's
# full car: car body, two Cooperrider bogies, four wheelsets on DTU's RSGEO 1:40 table, DYTSI's
# shear modulus 1.44e11 Pa (the FullCarParams default) and μ = 0.15. Side by side with DYTSI:
# `python bench/full_car.py --compare`; critical speeds: `vmv stability config/cases/dytsi_full_car.yaml`
/**:
  ros__parameters:
    scenario: dytsi_full_car
    full_car:
      speed_m_s: 40.0
      distance_m: 400.0
      spacing_m: 0.25
      contact:
        table: rsgeo
        path: ../../data/dtu-rsgeo/RSGEO_1o40.dat
      vehicle:
        creep_law: shen_hedrick_elkins
        friction_coefficient: 0.15
      track:
        alignment_amplitude_m: 0.0
        gauge_amplitude_m: 0.0
      stability:
        scan_speeds_m_s: [60.0, 160.0, 11]
        ramp_m_s2: -0.5
