# SUPERSEDED as the main job on 2026-12-17 (see specs/barun_dolomite.yaml); kept for the record:
# its phi_bar 89 deg and K_sigma 4 lie outside the parallel bond's stated BOUNDS (phi_bar <= 85,
# K_sigma <= 3), so it is no longer a calibration result rocklab would give.
# Barun dolomite with rocklab's own calibrated micro-parameters (the main job).
# Source: rocklab calibrate rocklab/data/datasets/barun_dolomite --start <the previous main job
# spec> --fidelity fast --seeds 3, on the packings of GENESIS_VERSION 3 (floaters re-seated, disks
# packed in a vessel): validation/calibration/barun_fast_genesis3/. At fast fidelity E is within
# 0.5 %, nu 2.0 %, theta 7.8 %, UCS 18 %; TS (53 %) and C (53 %) are not reachable together with
# UCS (UCS/TS and the envelope intercept, validation/calibration/README.md), and the search keeps
# the evaluation with the smallest worst error. The paper's own step-6 parameters are in
# specs/barun_dolomite_paper_step6.yaml.
schema_version: 1
name: barun-dolomite-parallel-bond-2026-12-13
description: "rocklab-calibrated parallel bond; UCS, Brazilian, triaxial 5/10/20 MPa on the paper's geometry"
specimens:
  rect:                       # Dang et al. 2021 Table 3: UCS and triaxial specimens
    shape: rectangle
    length_mm: 80
    width_mm: 40
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950
    seed: 1
  disk:                       # Table 3: Brazilian specimen
    shape: disk
    diameter_mm: 40
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950
    seed: 1
material:
  model: parallel_bond
  emod_gpa: 22.3195
  kratio: 1.25
  pb_emod_gpa: 13.3917
  pb_kratio: 1.25
  pb_tensile_mpa: 270.498
  strength_ratio: 4
  friction: 0.5
  pb_friction_angle_deg: 89
  pb_radius_multiplier: 1
tests:
  - {test: ucs, specimen: rect}
  - {test: brazilian, specimen: disk}
  - {test: triaxial, specimen: rect, confining_mpa: [5, 10, 20]}
run:
  damping: 0.7
  seed: 1
measured:
  dataset: ../rocklab/data/datasets/barun_dolomite
