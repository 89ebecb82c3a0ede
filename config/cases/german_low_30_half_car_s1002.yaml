# german_low_30_half_car on the project's own contact instead of DTU's table: the half car on new
# S1002 wheels and 60E1 rails inclined 1:40 (no half_car_contact_table: built from the profiles).
# Strongly nonlinear even at small amplitude (equivalent conicity 0.36 at 1 mm, 0.16 at 4.5 mm,
# flange root near 5 mm), so every linear estimator fails here too (issue 13's second column).
/**:
  ros__parameters:
    scenario: german_low_30_half_car_s1002
    vehicle_model: half_car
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
