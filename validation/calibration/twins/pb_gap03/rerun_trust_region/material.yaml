schema_version: 1
name: twin-pb-gap03-calibrated
description: calibrated by rocklab calibrate --model parallel_bond (tiny fidelity, verified at fast) to the data set twin-pb-gap03
specimens:
  rect:
    shape: rectangle
    width_mm: 16.0
    length_mm: 32.0
    seed: 1
    installation_gap_ratio: 0.24708239904870608
  disk:
    shape: disk
    diameter_mm: 20.0
    seed: 1
    installation_gap_ratio: 0.24708239904870608
material:
  model: parallel_bond
  emod_gpa: 23.89271501202797
  pb_emod_gpa: 14.335629007216781
  kratio: 2.472195763050748
  pb_kratio: 2.472195763050748
  pb_tensile_mpa: 87.59368672120686
  strength_ratio: 0.7781519082824766
  friction: 0.5
  pb_friction_angle_deg: 28.405005772242113
  pb_radius_multiplier: 1.0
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
