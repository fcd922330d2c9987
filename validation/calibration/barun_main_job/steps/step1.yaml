# Barun dolomite, the main job: a flat-jointed material calibrated by rocklab (issue 11).
# Source: rocklab calibrate rocklab/data/datasets/barun_dolomite --model flat_joint
#   --start validation/calibration/start_barun_flat_joint_gap05.yaml --fidelity fast --seeds 3
# (validation/calibration/barun_flat_joint_gap05/: 8 iterations, 120 lab tests; the best
# evaluation, iteration 8, at fast fidelity: UCS -14.5 %, TS +25.4 %, E +0.1 %, nu -17.7 %,
# theta +18.9 %, C -27.2 % against Dang et al. 2021 Table 1). Flat joints (2 elements, no slits)
# at every pair with a gap up to 0.5 mean radii (installation_gap_ratio); every parameter lies
# inside FlatJointParams.BOUNDS. theta and C are the Mohr-Coulomb line through the UCS and the
# triaxial peaks, as the paper fits them (run.envelope_fit). Its paper-geometry numbers are
# those this spec prints; validation/calibration/README.md says what they were when last run.
schema_version: 1
name: barun-dolomite
description: "rocklab-calibrated flat joint; UCS, Brazilian, triaxial 5/10/20 MPa on the paper's geometry"
specimens:
  rect:                       # Dang et al. 2021 Table 3: UCS and triaxial specimens
    shape: rectangle
    length_mm: 80
    width_mm: 40
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950
    seed: 1
    installation_gap_ratio: 0.5   # flat joints at every pair with a gap <= 0.5 mean radii
  disk:                       # Table 3: Brazilian specimen
    shape: disk
    diameter_mm: 40
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950
    seed: 1
    installation_gap_ratio: 0.5
material:
  model: flat_joint
  emod_gpa: 21.3174           # E* [GPa]
  kratio: 1.48743             # kappa* = k_n/k_s
  fj_tensile_mpa: 5.4804      # sigma_c of an element
  fj_cohesion_mpa: 58.3385    # c of an element
  friction: 1.03792           # mu (residual friction of a broken element)
  fj_friction_angle_deg: 30.0 # phi of a bonded element
  fj_radius_multiplier: 1.0   # lambda (interface half-length R = lambda min(R1, R2))
  fj_elements: 2              # N_r
  slit_fraction: 0.0
tests:
  - {test: ucs, specimen: rect}
  - {test: brazilian, specimen: disk}
  - {test: triaxial, specimen: rect, confining_mpa: [5, 10, 20]}
run:
  damping: 0.7
  seed: 1
measured:
  dataset: ../../../../rocklab/data/datasets/barun_dolomite
