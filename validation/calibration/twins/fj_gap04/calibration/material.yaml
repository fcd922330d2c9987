schema_version: 1
name: twin-fj-gap04-calibrated
description: calibrated by rocklab calibrate --model flat_joint (tiny fidelity, verified at fast) to the data set twin-fj-gap04
specimens:
  rect:
    shape: rectangle
    width_mm: 16.0
    length_mm: 32.0
    seed: 1
    installation_gap_ratio: 0.29199922314188853
  disk:
    shape: disk
    diameter_mm: 20.0
    seed: 1
    installation_gap_ratio: 0.29199922314188853
material:
  model: flat_joint
  emod_gpa: 29.895848320422292
  kratio: 1.867454858995694
  fj_tensile_mpa: 19.72716767569328
  fj_cohesion_mpa: 169.05104580437165
  friction: 1.0032910998670344
  fj_friction_angle_deg: 30.0
  fj_radius_multiplier: 1.0
  fj_elements: 2
  slit_fraction: 0.0
tests:
- test: ucs
  specimen: rect
  platen_velocity_m_s: 0.05
- test: brazilian
  specimen: disk
  platen_velocity_m_s: 0.05
- test: triaxial
  specimen: rect
  platen_velocity_m_s: 0.05
  confining_mpa:
  - 5.0
  - 10.0
  - 20.0
run:
  seed: 1
  envelope_fit: with_ucs
  packing_seeds:
  - 1
  - 2
  - 3
measured:
  dataset: ..
