schema_version: 1
name: barun-dolomite-calibrated
description: calibrated by rocklab calibrate --model flat_joint (fast fidelity) to rocklab/data/datasets/barun_dolomite
specimens:
  rect:
    shape: rectangle
    length_mm: 80.0
    width_mm: 40.0
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950.0
    seed: 1
    installation_gap_ratio: 0.5
  disk:
    shape: disk
    diameter_mm: 40.0
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950.0
    seed: 1
    installation_gap_ratio: 0.5
material:
  model: flat_joint
  emod_gpa: 21.317409426438044
  kratio: 1.487431028940803
  fj_tensile_mpa: 5.480396406165777
  fj_cohesion_mpa: 58.338516070368215
  friction: 1.0379235898187549
  fj_friction_angle_deg: 30.0
  fj_radius_multiplier: 1.0
  fj_elements: 2
  slit_fraction: 0.0
tests:
- test: ucs
  specimen: rect
- test: brazilian
  specimen: disk
- test: triaxial
  specimen: rect
  confining_mpa:
  - 5.0
  - 10.0
  - 20.0
run:
  damping: 0.7
  seed: 1
