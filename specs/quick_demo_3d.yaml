# The quick demo in 3D (issue 31): the shapes select the 3D engine. A 10 x 20 mm cylinder
# (UCS; confined at 2 and 5 MPa by 24 servoed planar facets) and a 10 x 5 mm disk3d
# (Brazilian), spheres of the paper's sizes, the parallel bond of quick_demo.yaml in its 3D form
# (PFC3D linearpbond). Not calibrated in 3D: a 2D material's parameters do not carry over
# (porosity, coordination and the Poisson ceiling differ), and the rigid facets over-confine
# (README, 3D). On a loaded 2-vCPU host (2026-12-25) it took 629 s wall (UCS 197 s, Brazilian
# 29 s, triaxial 447 s) and gave UCS 114.3 MPa, TS 13.17 MPa, E 17.95 GPa, nu 0.258, theta
# 59.7 deg, C 16.2 MPa; nu lies above the 1/4 of an elastic bonded sphere packing with
# kn >= ks (Zhao et al. 2018), which suggests cracking before half the peak (not investigated).
schema_version: 1
name: quick-demo-3d
specimens:
  core: {shape: cylinder, diameter_mm: 10, length_mm: 20, r_min_mm: 0.3, r_ratio: 1.66,
         installation_gap_ratio: 0.1, seed: 1}
  disk: {shape: disk3d, diameter_mm: 10, thickness_mm: 5, r_min_mm: 0.3, r_ratio: 1.66,
         installation_gap_ratio: 0.1, seed: 1}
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
  - {test: ucs, specimen: core}
  - {test: brazilian, specimen: disk}
  - {test: triaxial, specimen: core, confining_mpa: [2, 5]}
run: {seed: 1}
