# Issue 5's reference case with a realistic inertial sensor and odometry: german_low_30 plus
# drift of the absolute lateral displacement (random walk 0.2 mm/√s and 1 mm bias instability,
# 5 s) and of the yaw (1e-5 rad/√s ≈ 0.03 °/√h, 0.03 mrad bias instability, 5 s), and an odometry
# that reads 0.5 % long, with a 0.2 % scale wander over 200 m and 1 mm encoder noise
# (sim_core/sensor.py). The Kalman filter models the drift as bias random walks
# (inverse/kalman_model.py); truth and comparison stay on the true distance.
/**:
  ros__parameters:
    scenario: german_low_30_drift
    track_model: random
    run:
      speed_m_s: 30.0
      distance_m: 2000.0
    random_track:
      spectrum: german
      level: low
      seed: 7
      shortest_wavelength_m: 2.0
      longest_wavelength_m: 200.0
      run_in_m: 50.0
    sensor:
      lateral_noise_std_m: 0.0001
      yaw_noise_std_rad: 0.00005
      vertical_noise_std_m: 0.0001
      lateral_drift_m_per_sqrt_s: 0.0002
      lateral_drift_std_m: 0.001
      lateral_drift_time_s: 5.0
      yaw_drift_rad_per_sqrt_s: 0.00001
      yaw_drift_std_rad: 0.00003
      yaw_drift_time_s: 5.0
      odometry_scale_error: 0.005
      odometry_scale_drift_std: 0.002
      odometry_scale_drift_length_m: 200.0
      odometry_noise_std_m: 0.001
      seed: 3
    estimator:
      method: kalman
      kalman_lag_m: 10.0
      estimate_conicity: false
    pipeline:
      real_time_factor: 0.0
