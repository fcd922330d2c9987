# Barun dolomite with the paper's own calibrated micro-parameters: Dang et al. 2021, Table 6,
# step 6 (PFC2D), on the paper's geometry (Table 3). Compare the printed table with Table 7.
schema_version: 1
name: barun-dolomite-paper-step6
description: "Dang et al. 2021 Table 6 step 6 micro-parameters; UCS, Brazilian, triaxial 5/10/20 MPa"
specimens:
  rect:                       # Table 3: UCS and triaxial specimens
    shape: rectangle
    length_mm: 80
    width_mm: 40
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950
    seed: 1
    installation_gap_ratio: 0.3
  disk:                       # Table 3: Brazilian specimen
    shape: disk
    diameter_mm: 40
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950
    seed: 1
    installation_gap_ratio: 0.3
material:
  model: parallel_bond
  emod_gpa: 17.5              # E_c
  kratio: 2.1                 # k_n/k_s
  pb_emod_gpa: 10.5           # E_bar
  pb_kratio: 2.1              # kn_bar/ks_bar
  pb_tensile_mpa: 85.0        # sigma_c_bar
  strength_ratio: 0.8         # K_sigma = c_bar/sigma_c_bar
  friction: 0.5               # mu
  pb_friction_angle_deg: 85.0 # phi_bar
  pb_radius_multiplier: 1.3   # lambda
tests:
  - {test: ucs, specimen: rect}
  - {test: brazilian, specimen: disk}
  - {test: triaxial, specimen: rect, confining_mpa: [5, 10, 20]}
run:
  damping: 0.7
  seed: 1
measured:
  dataset: ../../../rocklab/data/datasets/barun_dolomite
