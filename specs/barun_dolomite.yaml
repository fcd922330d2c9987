# Barun dolomite, the main job: a flat-jointed material calibrated by rocklab (issue 11).
# Step 1, search: rocklab calibrate rocklab/data/datasets/barun_dolomite --model flat_joint
#   --start validation/calibration/start_barun_flat_joint_gap05.yaml --fidelity fast --seeds 3
#   (validation/calibration/barun_flat_joint_gap05/: 8 iterations, 120 lab tests; best worst
#   error 27.2 % at fast fidelity). Flat joints (2 elements, no slits) at every pair with a gap
#   up to 0.5 mean radii (installation_gap_ratio).
# Steps 2-7, corrections by hand at the paper's geometry (seed 1), each from the runs before it;
#   every step's spec, summary and UCS curve are in validation/calibration/barun_main_job/steps/
#   and steps.md tabulates them (python validation/calibration/barun_main_job/steps.py report).
#   What the steps measured: nu before cracking is the lattice value (kappa*-1)/(3 kappa*+1) and
#   pre-peak cracking adds 0.05-0.18 by half the peak (less with a higher sigma_c); theta rises
#   about 36 deg per unit of mu; TS follows sigma_c, UCS follows c.
# This spec is step 7: step 6 (kappa* 2.13, E* 22.45; worst 6.3 % on seed 1, but nu +10.1 % as a
#   mean over packing seeds 1-3) with kappa* 2.09 and E* 22.35, to centre nu's three-seed mean
#   (measured dnu/dkappa* 0.30 from steps 5a/5b). Steps 1-7 ran on the earlier build of the time
#   loop (fastmath 'contract'); on that build, on seed 1 it printed UCS -5.6 %, TS +1.9 %,
#   E +1.3 %, nu -8.2 %, theta +6.3 %, C +1.2 % (worst 8.2 %; the paper's PFC2D calibration:
#   8.4 %; barun_main_job/steps/step7_summary.json), and its UCS specimen failed in a band
#   after the peak (localization index 0.61 at 66 deg). On packing seeds 1-3 the means were
#   UCS -0.0 %, TS +2.1 %, E +1.2 %, nu +5.4 %, theta +7.2 %, C +4.0 % (worst 7.2 %;
#   barun_main_job/steps.md). On the current build (no 'contract', other packings, every loop
#   loaded from numba's cache) this spec, run on packing seeds 1-3, prints the means UCS
#   +2.0 %, TS +5.7 %, E +1.2 %, nu +9.6 %, theta +8.5 %, C +3.5 % (worst 9.6 %;
#   barun_main_job/summary.json, printed.txt).
#   Every parameter lies inside FlatJointParams.BOUNDS. theta and C
#   are the Mohr-Coulomb line through the UCS and the triaxial peaks, as the paper fits them.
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
  emod_gpa: 22.35             # E* [GPa]
  kratio: 2.09                # kappa* = k_n/k_s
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
  packing_seeds: [1, 2, 3]   # a packing is one sample: means and sds over three
measured:
  dataset: ../rocklab/data/datasets/barun_dolomite
