schema_version: 1
name: barun-dolomite-calibrated
description: calibrated by rocklab calibrate (fast fidelity) to rocklab/data/datasets/barun_dolomite
specimens:
  rect:
    shape: rectangle
    length_mm: 80.0
    width_mm: 40.0
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950.0
    seed: 1
  disk:
    shape: disk
    diameter_mm: 40.0
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950.0
    seed: 1
material:
  model: parallel_bond
  emod_gpa: 22.31945087199105
  kratio: 1.25
  pb_emod_gpa: 13.39170788402066
  pb_kratio: 1.25
  pb_tensile_mpa: 270.4983379526648
  strength_ratio: 4.0
  friction: 0.5
  pb_friction_angle_deg: 89.0
  pb_radius_multiplier: 1.0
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
