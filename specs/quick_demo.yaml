# A small, fast run (about 25 s on 2 cores; about 75 s the first time, which packs the specimens
# and compiles the kernels): the paper's step-6 material on a 20 x 40 mm specimen, UCS and Brazilian.
schema_version: 1
name: quick-demo
specimens:
  rect: {shape: rectangle, length_mm: 40, width_mm: 20, r_min_mm: 0.3, r_ratio: 1.66, seed: 1}
  disk: {shape: disk, diameter_mm: 20, r_min_mm: 0.3, r_ratio: 1.66, seed: 1}
material:
  model: parallel_bond
  emod_gpa: 17.5
  kratio: 2.1
  pb_emod_gpa: 10.5
  pb_kratio: 2.1
  pb_tensile_mpa: 85.0
  strength_ratio: 0.8
  friction: 0.5
  pb_friction_angle_deg: 85.0
  pb_radius_multiplier: 1.3
tests:
  - {test: ucs, specimen: rect}
  - {test: brazilian, specimen: disk}
run: {seed: 1}
