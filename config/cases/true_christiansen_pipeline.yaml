# Seed 002's vehicle driving the pipeline: the half car on a Cooperrider bogie (DYTSI parameters,
# REFERENCE.md §4) on DTU's RSGEO 1:40 contact table (data/dtu-rsgeo/,
# shipped with vmv), at 30 m/s over the centreline case of Fig. 4 (10 m, 2.5 mm).
# The axle sensor is slightly noisy. `vmv run --offline config/cases/true_christiansen_pipeline.yaml`
# This is the base of the seed-002 study (config/studies/true_christiansen.yaml).
/**:
  ros__parameters:
    scenario: true_christiansen_pipeline
    vehicle_model: half_car
    half_car_contact_table: ../../data/dtu-rsgeo/RSGEO_1o40.dat
    run:
      speed_m_s: 30.0
      distance_m: 2100.0
      spacing_m: 0.25
      initial_lateral_m: 0.0001  # a real vehicle is never exactly symmetric (run.initial_lateral_m)
    track:
      alignment_wavelength_m: 10.0
      alignment_amplitude_m: 0.0025
      gauge_amplitude_m: 0.0
      level_amplitude_m: 0.0
      run_in_m: 40.0
    half_car:
      creep_law: shen_hedrick_elkins
      friction_coefficient: 0.15
      shear_modulus_pa: 1.43836e11  # DYTSI's G = 2.1e11/(2(1-0.27)), the seed authors' code
    sensor:
      lateral_noise_std_m: 0.00005
      yaw_noise_std_rad: 0.000005
      seed: 1
    estimator:
      method: kinematic
    comparator:
      output_dir: runs
      transient_s: 20.0
