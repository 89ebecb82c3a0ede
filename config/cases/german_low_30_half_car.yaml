# Issue 5's reference case on seed 002's vehicle: the German-low random track of
# german_low_30.yaml (same seed, no longitudinal level: the half car has no vertical track input)
# under the half car on DTU's RSGEO 1:40 table (data/dtu-rsgeo/, shipped with vmv), at 30 m/s
# with the same sensor noise. The estimators model the half car (Wiener: its linearisation;
# kinematic: the table's conicity at the running amplitude; Kalman: its equivalent wheelset).
/**:
  ros__parameters:
    scenario: german_low_30_half_car
    vehicle_model: half_car
    half_car_contact_table: ../../data/dtu-rsgeo/RSGEO_1o40.dat
    track_model: random
    run:
      speed_m_s: 30.0
      distance_m: 2000.0
      initial_lateral_m: 0.0001
    random_track:
      spectrum: german
      level: low
      seed: 7
      shortest_wavelength_m: 2.0
      longest_wavelength_m: 200.0
      run_in_m: 50.0
      level_scale: 0.0
    sensor:
      lateral_noise_std_m: 0.0001
      yaw_noise_std_rad: 0.00005
      seed: 3
    estimator:
      method: kalman
      kalman_lag_m: 10.0
    pipeline:
      real_time_factor: 0.0
