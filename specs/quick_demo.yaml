# A small, fast run (about a minute on 2 cores): the paper's step-6 material on a 20 x 40 mm
# specimen (UCS), a 20 mm disk (Brazilian) and a 10 x 20 mm specimen confined at 2 and 5 MPa
# (triaxial), so a first run shows theta, C and the strength envelope.
schema_version: 1
name: quick-demo
specimens:
  rect: {shape: rectangle, length_mm: 40, width_mm: 20, r_min_mm: 0.3, r_ratio: 1.66, seed: 1}
  disk: {shape: disk, diameter_mm: 20, r_min_mm: 0.3, r_ratio: 1.66, seed: 1}
  small: {shape: rectangle, length_mm: 20, width_mm: 10, r_min_mm: 0.3, r_ratio: 1.66, seed: 1}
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
  - {test: triaxial, specimen: small, confining_mpa: [2, 5]}
run: {seed: 1}
