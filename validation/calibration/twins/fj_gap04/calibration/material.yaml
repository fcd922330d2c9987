schema_version: 1
name: twin-fj-gap04-calibrated
description: calibrated by rocklab calibrate --model flat_joint (tiny fidelity, verified at fast) to the data set twin-fj-gap04
specimens:
  rect:
    shape: rectangle
    width_mm: 16.0
    length_mm: 32.0
    seed: 1
    installation_gap_ratio: 0.46598618499471167
  disk:
    shape: disk
    diameter_mm: 20.0
    seed: 1
    installation_gap_ratio: 0.46598618499471167
material:
  model: flat_joint
  emod_gpa: 26.928681163992167
  kratio: 1.962058622134351
  fj_tensile_mpa: 18.2214472067374
  fj_cohesion_mpa: 123.3870609802303
  friction: 0.8093244226259746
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
