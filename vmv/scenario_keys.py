"""One-line description of every scenario key of :data:`vmv.scenario.SCHEMA`, unit in brackets.

ROS nodes publish these in their parameter descriptors and ``--help``; ``vmv scenario --keys``
lists them. :mod:`vmv.scenario` refuses at import a key that has none (``vehicle_model`` is
described from the vehicle registry). "Per axle box" is one of the two springs of a wheelset, one
each side; "per bogie side" one of the two secondary elements of a bogie, one each side.
"""

__all__ = ['DESCRIPTIONS']

#: Keys of the half car's and the full car's sections that mean the same in both (the bogie, its
#: suspension and the wheel–rail contact; sim_core/full_car.py). The body keys differ.
_BOGIE = {
    'wheelset_mass_kg': 'mass of each wheelset [kg]',
    'wheelset_roll_inertia_kg_m2': 'roll moment of inertia of each wheelset about its centre '
    '[kg m²]',
    'wheelset_spin_inertia_kg_m2': 'spin moment of inertia of each wheelset about its axle: '
    'gyroscopic moments and the spin deviation β [kg m²]',
    'wheelset_yaw_inertia_kg_m2': 'yaw moment of inertia of each wheelset about its centre '
    '[kg m²]',
    'frame_mass_kg': 'mass of each bogie frame [kg]',
    'frame_roll_inertia_kg_m2': 'roll moment of inertia of each bogie frame about its CoG [kg m²]',
    'frame_yaw_inertia_kg_m2': 'yaw moment of inertia of each bogie frame about its CoG [kg m²]',
    'half_wheelbase_m': 'half the bogie wheelbase: the wheelsets run this far ahead of and '
    'behind the bogie centre [m]',
    'frame_cog_height_m': 'height of the bogie frame CoG above the wheelset axles (the primary '
    'lateral springs act at axle height) [m]',
    'car_cog_height_m': 'height of the car body CoG above the bogie frame CoG [m]',
    'secondary_height_m': 'height of the secondary lateral springs and dampers above the frame '
    "CoG (DYTSI's s2) [m]",
    'primary_lateral_stiffness_n_per_m': 'lateral stiffness of the primary suspension per axle '
    'box (2 per wheelset), wheelset centre to frame at axle height [N/m]',
    'primary_longitudinal_stiffness_n_per_m': 'longitudinal stiffness of the primary suspension '
    'per axle box at ±primary_semi_spacing_m: wheelset yaw stiffness 2 k d² [N/m]',
    'primary_vertical_stiffness_n_per_m': 'vertical stiffness of the primary suspension per axle '
    'box at ±primary_semi_spacing_m, wheelset to frame [N/m]',
    'primary_vertical_damping_n_s_per_m': 'vertical damping of the primary suspension per axle '
    'box, parallel to its vertical spring (0: none, as DYTSI) [N s/m]',
    'primary_semi_spacing_m': 'lateral distance d of the primary longitudinal and vertical '
    'springs from the wheelset centre, each side [m]',
    'secondary_lateral_stiffness_n_per_m': 'lateral stiffness of the secondary suspension per '
    'bogie side (2 per bogie), frame to car body at secondary_height_m [N/m]',
    'secondary_vertical_stiffness_n_per_m': 'vertical stiffness of the secondary suspension per '
    'bogie side at ±secondary_semi_spacing_m, frame to car body [N/m]',
    'secondary_semi_spacing_m': 'lateral distance of the secondary vertical springs and dampers '
    'from the bogie centre, each side [m]',
    'secondary_longitudinal_stiffness_n_per_m': 'longitudinal stiffness of the secondary '
    'suspension per bogie side at ±secondary_yaw_semi_spacing_m: bogie yaw restraint 2 k w² '
    '[N/m]',
    'secondary_yaw_semi_spacing_m': 'lateral distance w of the secondary longitudinal (yaw) '
    'springs and dampers from the bogie centre, each side [m]',
    'secondary_vertical_damping_n_s_per_m': 'vertical damping of the secondary suspension per '
    'bogie side, parallel to its vertical spring [N s/m]',
    'secondary_lateral_damping_n_s_per_m': 'lateral damping of the secondary suspension per bogie '
    'side, parallel to its lateral spring [N s/m]',
    'secondary_yaw_damping_n_s_per_m': 'longitudinal (yaw) damping of the secondary suspension '
    'per bogie side at ±secondary_yaw_semi_spacing_m [N s/m]',
    'friction_coefficient': 'wheel–rail friction coefficient μ: saturation μN of the creep '
    "forces and Nadal's Y/Q limit (at most 1) [-]",
    'shear_modulus_pa': 'shear modulus G of wheel and rail steel in the Kalker creep forces '
    "G a b C_ij (and in Hertz for the project's own contact) [Pa]",
    'poisson_ratio': "Poisson's ratio ν of steel: Hertz and Kalker coefficients of the contact "
    'built from the profiles (empty half_car_contact_table) [-]',
    'gravity_m_s2': 'gravitational acceleration: static wheel loads and suspension preloads '
    '[m/s²]',
    'creep_law': 'saturation of the linear Kalker creep forces: shen_hedrick_elkins | polach '
    '(Polach 1999, with spin)',
}

DESCRIPTIONS: dict[str, str] = {
    'scenario': 'name of the run; the run folder is <comparator.output_dir>/<scenario>',
    'track_model': 'sinusoidal (section track) | random (section random_track: spectra of '
    'REFERENCE.md §7)',
    'half_car_contact_table': 'RSGEO contact table file for the half car and the full car '
    '(empty: S1002 on 60E1 '
    'at 1:40 from the project profiles)',
    'run.speed_m_s': 'constant forward speed [m/s]',
    'run.distance_m': 'length of the run along the track [m]',
    'run.spacing_m': 'distance between samples [m]',
    'run.flange_clearance_m': 'lateral play before flange contact, centred wheelset [m]',
    'run.initial_lateral_m': 'lateral displacement of every body of a nonlinear vehicle at the '
    'start [m]: breaks the mirror symmetry a perfect vehicle keeps on a symmetric gauge variation',
    'track.alignment_wavelength_m': 'wavelength of the sinusoidal alignment, the lateral '
    'deviation (y_left + y_right)/2 of the track centreline [m]',
    'track.alignment_amplitude_m': 'amplitude of the alignment, y to the left (0: none; at most '
    '0.05) [m]',
    'track.alignment_phase_rad': 'phase of the alignment sine at s = 0 (before the run-in window) '
    '[rad]',
    'track.gauge_wavelength_m': 'wavelength of the sinusoidal gauge deviation y_left - y_right '
    '[m]',
    'track.gauge_amplitude_m': 'amplitude of the gauge deviation, each rail moving half of it '
    'outward (0: none; at most 0.05) [m]',
    'track.gauge_phase_rad': 'phase of the gauge sine at s = 0 (before the run-in window) [rad]',
    'track.level_wavelength_m': 'wavelength of the sinusoidal longitudinal level, the mean '
    'vertical deviation of both rails, z up [m]',
    'track.level_amplitude_m': 'amplitude of the longitudinal level (0: none; at most 0.05; the '
    'nonlinear vehicles need 0) [m]',
    'track.level_phase_rad': 'phase of the level sine at s = 0 (before the run-in window) [rad]',
    'track.run_in_m': 'length L over which the irregularities rise from 0 by the window '
    '(1 - cos(π s/L))/2, so the vehicle starts centred [m]',
    'random_track.spectrum': 'irregularity spectrum: german (ERRI B176 alignment, level, gauge) | '
    'fra (FRA classes: alignment and level, no gauge)',
    'random_track.level': "track quality of the spectrum: low | high (german), '1' | '2' | '3' | "
    "'4' | '5' | '6' (fra, a quoted string; '6' the best track)",
    'random_track.seed': 'seed of the random wavenumbers and phases of the cosines (same seed, '
    'same track; >= 0)',
    'random_track.shortest_wavelength_m': 'shortest wavelength of the synthesised irregularities '
    '[m]',
    'random_track.longest_wavelength_m': 'longest wavelength of the synthesised irregularities '
    '(> the shortest) [m]',
    'random_track.components': 'cosines per irregularity, in log-spaced wavenumber bins between '
    'the longest and the shortest wavelength (10 … 100000)',
    'random_track.alignment_scale': 'factor on the alignment amplitudes of the spectrum (0: no '
    'alignment; at most 10) [-]',
    'random_track.gauge_scale': 'factor on the gauge amplitudes of the spectrum (0: no gauge '
    'deviation; at most 10) [-]',
    'random_track.level_scale': 'factor on the longitudinal level amplitudes of the spectrum (0: '
    'no level; at most 10) [-]',
    'random_track.run_in_m': 'length L over which the random irregularities rise from 0 by the '
    'window (1 - cos(π s/L))/2 [m]',
    **{f'half_car.{key}': text for key, text in _BOGIE.items()},
    'half_car.car_mass_kg': 'mass of the half car body the bogie carries (half the car) [kg]',
    'half_car.car_roll_inertia_kg_m2': 'roll moment of inertia of the half car body about its '
    'CoG (half the car) [kg m²]',
    'half_car.nadal_window_m': "derailment: distance over which a wheel's Y/Q must stay above "
    "Nadal's limit before the run stops (EN 14363: 2 m) [m]",
    'half_car.wheel_lift_window_m': 'wheel lift: distance a wheel must run without normal load '
    'before the run stops (0: at the first unloaded step) [m]',
    **{f'full_car.{key}': text for key, text in _BOGIE.items()},
    'full_car.frame_pitch_inertia_kg_m2': 'pitch moment of inertia of each bogie frame about its '
    'CoG [kg m²]',
    'full_car.car_mass_kg': 'mass of the car body, carried by both bogies [kg]',
    'full_car.car_roll_inertia_kg_m2': 'roll moment of inertia of the car body about its CoG '
    '[kg m²]',
    'full_car.car_pitch_inertia_kg_m2': 'pitch moment of inertia of the car body about its CoG '
    '[kg m²]',
    'full_car.car_yaw_inertia_kg_m2': 'yaw moment of inertia of the car body about its CoG '
    '[kg m²]',
    'full_car.bogie_semi_spacing_m': 'half the distance between the bogie centres, which sit at '
    "±this from the car centre (DYTSI's u1) [m]",
    'full_car.car_spring_seat_depth_m': "depth of the car body's secondary spring seats below its "
    "CoG (DYTSI's v4): pendulum term of the preloaded springs [m]",
    'full_car.frame_secondary_seat_height_m': "height of the frame's secondary spring seats above "
    "its CoG (DYTSI's v1 + v2): pendulum term of the preload [m]",
    'full_car.frame_primary_seat_height_m': 'height above the frame CoG at which the frame rests '
    "on its primary springs (DYTSI's v1): pendulum term [m]",
    'full_car.dytsi_wheelset_moments': "true: DYTSI's wheelset moments (no roll moment r F_y, "
    'body-axis gyroscopic terms), for the comparison with DYTSI only',
    'full_car.measuring_wheelset': 'wheelset carrying the axle sensor: 1 (leading wheelset of the '
    'leading bogie) … 4 (trailing wheelset of the trailing bogie)',
    'vehicle.mass_kg': 'mass of the linear wheelset, laterally and vertically (unsprung mass) '
    '[kg]',
    'vehicle.yaw_inertia_kg_m2': 'yaw moment of inertia of the linear wheelset about its centre '
    '[kg m²]',
    'vehicle.contact_semi_distance_m': 'half the lateral distance b between the contact points of '
    'the two wheels of the linear wheelset [m]',
    'vehicle.rolling_radius_m': 'rolling radius r0 of the centred wheels of the linear wheelset '
    '[m]',
    'vehicle.conicity': 'equivalent conicity γ of the linear wheelset: rolling-radius difference '
    'Δr = 2γ(y - y_t) (at most 1) [-]',
    'vehicle.lateral_stiffness_n_per_m': 'primary lateral stiffness c_y of the linear wheelset to '
    'its frame, both axle boxes together [N/m]',
    'vehicle.yaw_stiffness_n_m_per_rad': 'primary yaw stiffness c_ψ of the linear wheelset to its '
    'frame, both axle boxes together (2 k_x d²) [N m/rad]',
    'vehicle.shear_modulus_pa': "shear modulus G of wheel and rail steel in Kalker's creep "
    'coefficients f_ii = G a b C_ii of the linear wheelset [Pa]',
    'vehicle.contact_semi_axis_a_m': 'longitudinal semi-axis a of the Hertz contact ellipse of '
    'each wheel (along the rail) [m]',
    'vehicle.contact_semi_axis_b_m': 'lateral semi-axis b of the Hertz contact ellipse of each '
    'wheel (across the rail) [m]',
    'vehicle.kalker_c11': "Kalker's longitudinal creep coefficient C11 at the contact's a/b and "
    'ν [-]',
    'vehicle.kalker_c22': "Kalker's lateral creep coefficient C22 at the contact's a/b and ν [-]",
    'vehicle.wheel_load_n': 'static vertical load of each wheel: Hertz contact stiffness of the '
    'vertical model, Y/Q and creep utilisation [N]',
    'vehicle.friction_coefficient': 'wheel–rail friction coefficient μ of the linear wheelset: '
    'its creep utilisation |F|/(μ Q) [-]',
    'vertical.primary_stiffness_n_per_m': 'vertical stiffness of the primary suspension of the '
    'wheelset, both axle boxes together, to a frame at constant height [N/m]',
    'vertical.primary_damping_n_s_per_m': 'vertical damping of the primary suspension of the '
    'wheelset, both axle boxes together [N s/m]',
    'vertical.static_penetration_m': 'Hertz normal approach δ0 of each wheel under its static '
    'load: contact stiffness 3 N0/(2 δ0) per wheel [m]',
    'sensor.lateral_noise_std_m': 'standard deviation of the white noise on the measured lateral '
    'displacement of the axle [m]',
    'sensor.yaw_noise_std_rad': 'standard deviation of the white noise on the measured yaw angle '
    'of the axle [rad]',
    'sensor.lateral_rate_noise_std_m_s': 'standard deviation of the white noise on the measured '
    'lateral velocity ẏ [m/s]',
    'sensor.yaw_rate_noise_std_rad_s': 'standard deviation of the white noise on the measured yaw '
    'rate ψ̇ [rad/s]',
    'sensor.lateral_bias_m': 'constant bias of the measured lateral displacement [m]',
    'sensor.yaw_bias_rad': 'constant bias of the measured yaw angle (e.g. a misaligned gyro) '
    '[rad]',
    'sensor.vertical_noise_std_m': 'standard deviation of the white noise on the measured '
    'vertical displacement of the axle [m]',
    'sensor.lateral_drift_m_per_sqrt_s': 'intensity q of the random walk of the lateral '
    'displacement error, variance q² t [m/√s]',
    'sensor.lateral_drift_std_m': 'standard deviation σ of the Gauss–Markov bias instability of '
    'the lateral displacement [m]',
    'sensor.lateral_drift_time_s': 'correlation time τ of the lateral Gauss–Markov drift '
    '(correlation length v τ) [s]',
    'sensor.yaw_drift_rad_per_sqrt_s': 'intensity q of the random walk of the yaw error, variance '
    'q² t [rad/√s]',
    'sensor.yaw_drift_std_rad': 'standard deviation σ of the Gauss–Markov bias instability of the '
    'yaw angle [rad]',
    'sensor.yaw_drift_time_s': 'correlation time τ of the yaw Gauss–Markov drift (correlation '
    'length v τ) [s]',
    'sensor.odometry_scale_error': 'constant scale error ε of the reported distance, e.g. a worn '
    'wheel (|ε| <= 0.05) [-]',
    'sensor.odometry_scale_drift_std': 'standard deviation of the Gauss–Markov variation of the '
    'odometry scale factor, slip and slide (<= 0.01) [-]',
    'sensor.odometry_scale_drift_length_m': 'correlation length of the Gauss–Markov variation of '
    'the odometry scale factor [m]',
    'sensor.odometry_noise_std_m': 'standard deviation of the white reading noise of the reported '
    'distance, encoder quantisation (<= spacing/100) [m]',
    'sensor.frame_yaw_rate': 'a gyro on the bogie frame of the instrumented axle: its yaw rate '
    'is measured and published (bogie_1/yaw_rate; needs a vehicle with a bogie frame)',
    'sensor.frame_yaw_rate_noise_std_rad_s': 'standard deviation of the white noise on the '
    'measured bogie-frame yaw rate [rad/s]',
    'sensor.axlebox_lateral_acceleration': 'an accelerometer on the axle box of the instrumented '
    'axle: the wheelset lateral acceleration is measured and published '
    '(wheelset_1/lateral_acceleration)',
    'sensor.axlebox_lateral_acceleration_noise_std_m_s2': 'standard deviation of the white noise '
    'on the measured axle-box lateral acceleration [m/s²]',
    'sensor.seed': 'seed of the sensor errors (white noise, drift and odometry streams; same '
    'seed, same errors; >= 0)',
    'estimator.method': 'live estimator: raw | kinematic | kalman | unscented (wiener, '
    'kalman_rts, kalman_full and unscented_rts are computed offline in every report)',
    'estimator.pass_wavelength_m': 'Kaiser low-pass of the raw, kinematic and wiener alignment and '
    'of the level: wavelengths >= this pass [m]',
    'estimator.stop_wavelength_m': 'Kaiser low-pass: wavelengths <= this are stopped (shorter than '
    'the pass wavelength, >= 2 sample spacings) [m]',
    'estimator.kalman_lag_m': 'kalman: fixed-lag smoothing distance behind the newest sample '
    '(0: filter only; at most 200) [m]',
    'estimator.unscented_lag_m': 'unscented: fixed-lag smoothing distance behind the newest '
    'sample (0: filter only; at most 200) [m]',
    'estimator.estimate_conicity': 'kalman and kalman_rts: also estimate the equivalent conicity '
    "as a state, from the vehicle's as the initial guess",
    'estimator.model_stiffness_error': "relative error of the estimators' primary suspension "
    'stiffnesses against the simulated vehicle (0.1: 10 % stiffer)',
    'estimator.model_friction_error': "relative error of the estimators' friction coefficient",
    'estimator.model_mass_error': "relative error of the estimators' wheelset mass",
    'estimator.model_contact_table': "the estimators' own RSGEO contact table for the half car "
    "(empty: the simulator's; relative to the scenario file), e.g. a new profile against a worn one",
    'comparator.output_dir': 'folder that receives the run folder <scenario>/',
    'comparator.idle_timeout_s': 'wall time without messages after which the comparator '
    'finalises the run with whatever is missing counted as dropped [s]',
    'comparator.section_m': 'length of the sections a report is computed over [m]: a longer '
    'run (from 1.5 sections) gets its metrics per section and pooled over all',
    'comparator.transient_s': 'simulated time left out of the evaluation (transient) [s]; the '
    'evaluation also starts after the track run-in',
    'pipeline.real_time_factor': 'simulated seconds per wall-clock second (0: unpaced)',
    'pipeline.subscriber_timeout_s': 'how long the simulator waits for its subscribers [s]',
    'pipeline.min_subscribers': 'subscribers every simulator topic needs before the run starts',
    'pipeline.estimators': 'estimator nodes the simulator waits for (they add to the '
    'subscribers of vehicle/measurement and vehicle/odometry)',
    'stability.scan_first_m_s': 'vmv stability: first speed of the eigenvalue scan [m/s]',
    'stability.scan_last_m_s': 'vmv stability: last speed of the eigenvalue scan [m/s]',
    'stability.scan_count': 'vmv stability: speeds in the eigenvalue scan',
    'stability.ramp_m_s2': 'vmv stability: acceleration of the ramp down the hunting branch '
    '(< 0) [m/s²]',
    'kinematic.support': 'tangent (rails on straight track) | roller_rig (wheels on rollers of '
    'kinematic.roller_radius_m)',
    'kinematic.roller_radius_m': 'roller_rig: radius R of the rollers that carry the wheels [m]',
    'kinematic.profiles': 'toroidal (analytic wheel and rail, seed 000 §2.3) | tabulated '
    '(kinematic.wheel on kinematic.rail)',
    'kinematic.contact_half_distance_m': 'toroidal: half the lateral distance b between the '
    'contact points of the centred wheelset [m]',
    'kinematic.rolling_radius_m': 'toroidal: rolling radius r0 of the centred wheel [m]',
    'kinematic.cone_angle_rad': 'toroidal: contact angle α of the centred contact, the tread '
    'slope (0 < α < 0.5) [rad]',
    'kinematic.wheel_profile_radius_m': 'toroidal: transverse radius ρw of the concave wheel tread '
    '(larger than the rail head radius) [m]',
    'kinematic.rail_profile_radius_m': 'toroidal: transverse radius ρr of the rail head (0: a '
    'knife-edge rail) [m]',
    'kinematic.wheel': 'tabulated: wheel profile, s1002 or a file (.prw, or y z text in mm)',
    'kinematic.rail': 'tabulated: rail profile, 60e1 or a file (.prr, or y z text in mm)',
    'kinematic.rail_cant_rad': 'tabulated: inclination of the rails toward the track centre '
    '(1:40 is 0.025) [rad]',
    'kinematic.gauge_m': 'tabulated: track gauge between the gauge points 14 mm below the rail '
    'tops [m]',
    'kinematic.flange_back_distance_m': 'tabulated: distance between the flange backs of the two '
    'wheels [m]',
    'kinematic.nominal_radius_m': 'tabulated: nominal rolling radius of the wheels at their tape '
    'circles [m]',
    'kinematic.amplitudes_m': 'lateral amplitudes ŷ of the wheelset at which vmv kinematic gives '
    'the finite-amplitude wavelength [m]',
}
