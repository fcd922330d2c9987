# Barun dolomite with rocklab's own calibrated micro-parameters (the main job).
# Source: rocklab calibrate rocklab/data/datasets/barun_dolomite --fidelity fast --seeds 3
# (validation/calibration/barun_fast/): UCS and E matched within 1 %, nu within 6 % (k_n/k_s at
# its lower bound 1), theta within 9 % (phi_bar at 89 deg); TS and C not reachable by the
# parallel bond (UCS/TS tops out near 15 against the measured 20.4). The paper's own step-6
# parameters are in specs/barun_dolomite_paper_step6.yaml.
schema_version: 1
name: barun-dolomite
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
  emod_gpa: 23.8961
  kratio: 1
  pb_emod_gpa: 14.3377
  pb_kratio: 1
  pb_tensile_mpa: 343.092
  strength_ratio: 5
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
