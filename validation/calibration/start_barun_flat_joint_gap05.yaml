# Calibration start (issue 11): flat joints on specimens bonded at installation gap g_i = 0.5 R.
# From a one-seed probe at fast fidelity (16 x 32 mm, 20 mm disk; 2026-12-17): E* 31.4 GPa,
# kappa* 1.8, sigma_c 19.6 MPa, c 196 MPa, mu 0.75, phi 30 deg, lambda 1, N_r 2, no slits gave
# UCS 421 MPa, TS 19.5 MPa (UCS/TS 21.6), E 34.2 GPa, nu 0.277, theta 55.8 deg (triaxial peaks
# only), intercept ratio 0.98. Here the moduli and strengths are scaled to Barun's E and UCS
# (Dang et al. 2021 Table 1) and kappa* lowered for nu; the search refines every one of them.
schema_version: 1
name: barun-dolomite-start-flat-joint-gap05
description: "calibration start: flat joints bonded at installation gap 0.5 mean radii"
specimens:
  rect:
    shape: rectangle
    length_mm: 80
    width_mm: 40
    seed: 1
    installation_gap_ratio: 0.5   # flat joints at every pair with a gap up to 0.5 mean radii
  disk:
    shape: disk
    diameter_mm: 40
    seed: 1
    installation_gap_ratio: 0.5
material:
  model: flat_joint
  emod_gpa: 22.16
  kratio: 1.5
  fj_tensile_mpa: 7.43
  fj_cohesion_mpa: 74.3
  friction: 0.75
  fj_friction_angle_deg: 30.0
  fj_radius_multiplier: 1.0
  fj_elements: 2
  slit_fraction: 0.0
tests:
  - {test: ucs, specimen: rect}
  - {test: brazilian, specimen: disk}
  - {test: triaxial, specimen: rect, confining_mpa: [5, 10, 20]}
run:
  damping: 0.7
  seed: 1
measured:
  dataset: ../../rocklab/data/datasets/barun_dolomite
