# Barun dolomite, the main job: a flat-jointed material calibrated by rocklab (issue 11).
# Step 1, search: rocklab calibrate rocklab/data/datasets/barun_dolomite --model flat_joint
#   --start validation/calibration/start_barun_flat_joint_gap05.yaml --fidelity fast --seeds 3
#   (validation/calibration/barun_flat_joint_gap05/: 8 iterations, 120 lab tests; best worst
#   error 27.2 % at fast fidelity). Flat joints (2 elements, no slits) at every pair with a gap
#   up to 0.5 mean radii (installation_gap_ratio).
# Step 2, a correction at the paper's geometry, made by hand from the step-1 material's run
#   there (validation/calibration/barun_main_job/step1_*: UCS -20.9 %, TS -28.8 %, E +4.3 %,
#   nu -36.4 %, theta +11.6 %, C -23.3 %): strengths x 1.33 (the exact common scaling that
#   balances UCS, TS and C), kappa* 1.487 -> 1.79 and mu 1.038 -> 0.85 (the step-1 search's
#   measured sensitivities of nu and theta), E* x 1.065 (for E and the kappa* change).
#   That printed UCS +3.0 %, TS -35.7 %, E +4.4 %, nu +11.1 %, theta -3.7 %, C +32.7 %
#   (barun_main_job/step2_*).
# Step 3, by hand again: sigma_c x 1.5 and c x 0.95, to bring UCS/TS from 32.6 back to Barun's
#   20.4. This spec printed UCS -1.2 %, TS -6.8 %, E +6.7 %, nu -26.0 %, theta -2.5 %,
#   C +24.3 % (validation/calibration/barun_main_job/printed.txt): worst 26.0 %, not yet the
#   paper's 8.4 %. Every parameter lies inside FlatJointParams.BOUNDS. theta and C are the
#   Mohr-Coulomb line through the UCS and the triaxial peaks, as the paper fits them.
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
  emod_gpa: 22.45             # E* [GPa]
  kratio: 2.13                # kappa* = k_n/k_s
  fj_tensile_mpa: 12.8        # sigma_c of an element
  fj_cohesion_mpa: 69.0       # c of an element
  friction: 1.01              # mu (residual friction of a broken element)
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
  packing_seeds: [2, 3]
measured:
  dataset: ../../../../rocklab/data/datasets/barun_dolomite
