# Seed 002's parameter study (True & Christiansen) on the project's half car: centreline and gauge
# irregularities of wavelength 2.5-35 m and amplitude 1-6 mm at 30 m/s (below the critical speed)
# and 60 m/s, every estimator scored on each run.
# Amplitudes are those of the left rail, as in the paper: a gauge case moves the rails in
# opposition, so its gauge varies by twice the amplitude. Each run is evaluated after 100 s of
# transient at both speeds (the paper's figure for 60 m/s; it outlasts the vehicle's least damped
# lateral mode, the car-body sway at 0.2 Hz decaying as exp(-0.052 t): after 100 s 0.6 % of it is
# left, after the 20 s used before 35 %), over 1500 m (at least 42 forcing cycles).
# `vmv sweep config/studies/true_christiansen.yaml --workers 2`; report.md lists the paper's
# cases beside the project's. config/studies/true_christiansen_bands.yaml follows the gauge
# motions on a finer wavelength grid (where the paper's rows fall next to a change of motion).
study:
  name: true_christiansen
  base: ../cases/true_christiansen_pipeline.yaml
  axes:
    speed:
      - {label: 30, run.speed_m_s: 30.0, comparator.transient_s: 100.0, run.distance_m: 4500.0}
      - {label: 60, run.speed_m_s: 60.0, comparator.transient_s: 100.0, run.distance_m: 7500.0}
    wavelength_m: [2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0, 22.5, 25.0, 27.5, 30.0, 32.5, 35.0]
    amplitude_m: [0.001, 0.0025, 0.004, 0.005, 0.0055, 0.006]
    kind:
      - {label: centreline, track.alignment_wavelength_m: $wavelength_m, track.alignment_amplitude_m: $amplitude_m, track.gauge_amplitude_m: 0.0}
      - {label: gauge, track.gauge_wavelength_m: $wavelength_m, track.gauge_amplitude_m: 2*$amplitude_m, track.alignment_amplitude_m: 0.0}
  maps:
    x: wavelength_m
    y: amplitude_m
    facets: [speed, kind]
  paper:
    # 30 m/s, centreline (section 4, Figs. 3-5)
    - {figure: '3', where: {speed: 30, kind: centreline, wavelength_m: 30.0}, expect: '1:1',
       paper: 'same period and phase as the track; larger amplitude, growing with the disturbance while the amplification decreases'}
    - {figure: 4(a), where: {speed: 30, kind: centreline, wavelength_m: 10.0, amplitude_m: 0.001}, expect: '1:1',
       paper: 'same period; amplitude smaller than the disturbance, phase lag pi'}
    - {figure: 4(b-f), where: {speed: 30, kind: centreline, wavelength_m: 10.0, amplitude_m: 0.0025},
       paper: 'amplitude larger than the disturbance, small phase lag; with growing amplitude non-sinusoidal, then presumably chaotic'}
    - {figure: 5(a-b), where: {speed: 30, kind: centreline, wavelength_m: 2.5}, expect: none,
       paper: 'wheelset amplitude indistinguishable from 0'}
    - {figure: 5(c-d), where: {speed: 30, kind: centreline, wavelength_m: 5.0}, expect: '1:1',
       paper: 'much smaller than the track amplitude, phase lag pi; non-sinusoidal for larger amplitudes'}
    # 30 m/s, gauge, amplitude of the left rail (Figs. 6-8)
    - {figure: 6, where: {speed: 30, kind: gauge, wavelength_m: 5.0}, expect: '2:1',
       paper: 'response at twice the forcing wavelength; with growing amplitude larger than the gauge oscillation, changing shape'}
    - {figure: 7(a-b), where: {speed: 30, kind: gauge, wavelength_m: 7.5, amplitude_m: 0.005}, expect: '2:1',
       paper: 'short wavelengths: amplitude larger than the gauge oscillation, twice its wavelength'}
    - {figure: 7(c), where: {speed: 30, kind: gauge, wavelength_m: 10.0, amplitude_m: 0.005}, expect: none,
       paper: 'the wheelset oscillations vanish'}
    - {figure: 7(d), where: {speed: 30, kind: gauge, wavelength_m: 12.5, amplitude_m: 0.005}, expect: '1:1',
       paper: 'larger amplitude than the gauge, offset from the centreline, same wavelength'}
    - {figure: 8(a), where: {speed: 30, kind: gauge, wavelength_m: 15.0, amplitude_m: 0.005}, expect: '2:2',
       paper: 'period doubling: a 2:2 motion, offset'}
    - {figure: 8(b), where: {speed: 30, kind: gauge, wavelength_m: 17.5, amplitude_m: 0.005}, expect: '1:1',
       paper: '1:1 with a phase difference of pi, offset, smaller than the gauge'}
    - {figure: 8(c), where: {speed: 30, kind: gauge, wavelength_m: 20.0, amplitude_m: 0.005}, expect: '1:1',
       paper: '1:1, amplitude reduced, offset'}
    - {figure: 8(d), where: {speed: 30, kind: gauge, wavelength_m: 22.5, amplitude_m: 0.005}, expect: none,
       paper: 'the oscillation of the leading wheelset vanishes'}
    - {figure: 8(e), where: {speed: 30, kind: gauge, wavelength_m: 25.0, amplitude_m: 0.005}, expect: '2:3',
       paper: '2:3 synchronised motion (2.5 mm swings with a small fast oscillation between)'}
    - {figure: 8(f), where: {speed: 30, kind: gauge, wavelength_m: 27.5, amplitude_m: 0.005}, expect: '2:3',
       paper: '2:3 repeated with smaller amplitudes'}
    # 60 m/s, after 100 s of transient (Figs. 9-10)
    - {figure: 9(a-c), where: {speed: 60, kind: centreline, wavelength_m: 10.0, amplitude_m: 0.0025},
       paper: 'period 8:3 or 7:4 synchronisations, or no period within 30 forcing periods (wavelengths and amplitudes of Fig. 9 unpublished: shown for one case)'}
    - {figure: 10(a), where: {speed: 60, kind: gauge, wavelength_m: 10.0, amplitude_m: 0.0055}, expect: '2:5',
       paper: 'period 2:5, similar to the 2:1 motion of Fig. 7(a)'}
    - {figure: 10(b), where: {speed: 60, kind: gauge, wavelength_m: 20.0, amplitude_m: 0.0055}, expect: '1:1',
       paper: 'period 1:1'}
    - {figure: 10(c), where: {speed: 60, kind: gauge, wavelength_m: 30.0, amplitude_m: 0.0055}, expect: '2:3',
       paper: 'period 2:3 like Fig. 8(e)'}
    - {figure: 10(d), where: {speed: 60, kind: gauge, wavelength_m: 32.5, amplitude_m: 0.0055}, expect: none,
       paper: 'the wheelset oscillation vanishes'}
    - {figure: 10(e-f), where: {speed: 60, kind: gauge, wavelength_m: 35.0, amplitude_m: 0.0055}, expect: '2:5',
       paper: 'period 2:5: an extra swing of the largest amplitude (small loops on the phase portrait)'}
