# german_low_30_half_car_s1002 with the nonlinear streaming estimator live in the estimator node:
# the unscented filter on the reduced half car with 20 m fixed-lag smoothing (estimator.method
# unscented), paced at real time, as on a measuring train. `vmv run` (DDS) or `vmv run --offline`.
/**:
  ros__parameters:
    scenario: german_low_30_half_car_s1002_unscented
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
      method: unscented
      unscented_lag_m: 20.0
    pipeline:
      real_time_factor: 1.0
