schema_version: 1
name: barun-dolomite-calibrated
description: calibrated by rocklab calibrate --model flat_joint (tiny fidelity, verified at dataset) to the data set barun-dolomite
specimens:
  rect:
    shape: rectangle
    width_mm: 40.0
    length_mm: 80.0
    seed: 1
    installation_gap_ratio: 0.48405326973711693
  disk:
    shape: disk
    diameter_mm: 40.0
    seed: 1
    installation_gap_ratio: 0.48405326973711693
material:
  model: flat_joint
  emod_gpa: 21.0315282934772
  kratio: 1.7679478320413848
  fj_tensile_mpa: 9.019830841531421
  fj_cohesion_mpa: 69.70198089971515
  friction: 1.0438960520120015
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
  dataset: ../../../rocklab/data/datasets/barun_dolomite
