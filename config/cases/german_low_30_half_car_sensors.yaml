# german_low_30_half_car with the extra sensors of an in-service system: a gyro on the bogie
# frame (its yaw rate, MEMS-grade white noise 1e-3 rad/s over the 60 Hz of the 0.25 m grid at
# 30 m/s) and an accelerometer on the axle box (the wheelset's lateral acceleration, 0.05 m/s²
# of white noise: an industrial accelerometer's own noise is about ten times less, the rest
# stands for the unmodelled high-frequency vibration of a real axle box). The report's
# estimators.kalman_full.alignment.sensor_ablation says what each sensor adds.
/**:
  ros__parameters:
    scenario: german_low_30_half_car_sensors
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
      frame_yaw_rate: true
      frame_yaw_rate_noise_std_rad_s: 0.001
      axlebox_lateral_acceleration: true
      axlebox_lateral_acceleration_noise_std_m_s2: 0.05
      seed: 3
    estimator:
      method: kalman
      kalman_lag_m: 10.0
    pipeline:
      real_time_factor: 0.0
