# The trust flag on random track, held out: trust_random.yaml with five other track seeds (6-10),
# used to set none of the flag's limits. German-low alignment under seed 002's half car, five track
# seeds on each contact (DTU's RSGEO table and S1002 / 60E1) at full and 0.3 amplitude, 2 km at
# 30 m/s. Its report.md counts every estimator's 200 m windows by trust flag and D1 verdict.
# `vmv sweep trust_random_holdout --workers 2`
study:
  name: trust_random_holdout
  base: ../cases/german_low_30_half_car.yaml
  axes:
    random_track.seed: [6, 7, 8, 9, 10]
    contact:
      - {label: dtu_rsgeo}
      - {label: s1002_60e1, half_car_contact_table: ''}
    random_track.alignment_scale: [1.0, 0.3]
