# The calibration study of Dang et al. (2021), section 3.3: nine micro-parameters at the four
# levels of their Table 4, arranged in the L32(4^9) orthogonal table of their Table 5 (rows in
# the paper's run order, so design_row k is the paper's run k), on the paper's geometry
# (Table 3) with every test of the paper: UCS, Brazilian, triaxial at 5/10/20 MPa.
#   rocklab study run specs/study_l32_paper.yaml --out studies/l32-paper
#   rocklab study status studies/l32-paper          # any time; results.csv is always current
#   rocklab study resume studies/l32-paper          # after a kill, continues where it stopped
#   rocklab analyze anova studies/l32-paper/results.csv \
#       --factors Ec_GPa,Ec_bond_GPa,kn_ks,kn_ks_bond,sigma_c_bond_MPa,K_sigma,mu,phi_bond_deg,lambda \
#       --responses ucs_mpa,tensile_strength_mpa,young_gpa,poisson,friction_angle_deg,cohesion_mpa
# `rows: pydoe3` would use pyDOE3's L32(4^9) instead: also strength-2 orthogonal, other rows.
schema_version: 1
name: l32-paper
description: "Dang et al. 2021 Tables 4-5: L32(4^9) orthogonal design of the PBM micro-parameters"
base_spec: barun_dolomite_paper_step6.yaml   # Table 6 step 6 material; factors override it
design:
  kind: orthogonal
  array: L32(4^9)
  rows: paper_table5
  factors:                       # Table 4, levels 1..4
    Ec_GPa: [5, 15, 25, 35]
    Ec_bond_GPa: [5, 15, 25, 35]
    kn_ks: [1, 2, 3, 4]
    kn_ks_bond: [1, 2, 3, 4]
    sigma_c_bond_MPa: [25, 45, 65, 85]
    K_sigma: [0.8, 1.0, 1.2, 1.4]
    mu: [0.2, 0.4, 0.6, 0.8]
    phi_bond_deg: [15, 30, 45, 60]
    lambda: [0.6, 0.8, 1.0, 1.2]
mapping:                         # paper symbol -> ParallelBondParams field
  Ec_GPa: emod_gpa               # E_c
  Ec_bond_GPa: pb_emod_gpa       # E_bar
  kn_ks: kratio                  # k_n/k_s
  kn_ks_bond: pb_kratio          # kn_bar/ks_bar
  sigma_c_bond_MPa: pb_tensile_mpa   # sigma_c_bar
  K_sigma: strength_ratio        # c_bar/sigma_c_bar
  mu: friction                   # mu
  phi_bond_deg: pb_friction_angle_deg  # phi_bar
  lambda: pb_radius_multiplier   # lambda
replicates: 1                    # packing seed of the base spec (1)
responses: [ucs_mpa, tensile_strength_mpa, young_gpa, poisson, friction_angle_deg, cohesion_mpa]
options:
  retries: 1
  hdf5: true                     # keep runs/<run_id>.h5 (curves, cracks, frames) when possible
