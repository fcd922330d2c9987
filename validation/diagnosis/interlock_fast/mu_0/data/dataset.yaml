# rocklab measured data set; format: rocklab/data/dataset_format.md
name: engine-rolling-friction-0
rock: synthetic
source: "rocklab engine, fast fidelity, seeds [101, 102, 103, 104, 105], extensions {'rolling_friction': 0.0}"
properties:
  ucs_mpa: 87.99308773195511
  tensile_strength_mpa: 14.186286738265988
  young_gpa: 18.55779174002954
specimens:
- id: U101
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U101.csv
  peak_stress_mpa: 91.41072020337126
- id: B101
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 20.2828945401235
- id: T8s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 114.9673758031748
- id: T16s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 137.7401320740265
- id: T32s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 176.1559052789764
- id: T48s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 211.49045687023298
- id: U102
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U102.csv
  peak_stress_mpa: 74.65028221146922
- id: B102
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 13.212585323012735
- id: T8s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 104.00251063256911
- id: T16s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 120.48670125942382
- id: T32s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 159.99176867268787
- id: T48s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 194.41990299960304
- id: U103
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U103.csv
  peak_stress_mpa: 91.82036093995112
- id: B103
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 13.927376741310198
- id: T8s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 112.70667731027464
- id: T16s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 129.29393816756436
- id: T32s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 163.4059456341058
- id: T48s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 200.59844286668286
- id: U104
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U104.csv
  peak_stress_mpa: 96.81763563296931
- id: B104
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 10.96597726984259
- id: T8s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 122.09578713894773
- id: T16s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 139.9174028835487
- id: T32s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 184.02356283698958
- id: T48s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 226.43606600370262
- id: U105
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U105.csv
  peak_stress_mpa: 85.26643967201471
- id: B105
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 12.542599817040914
- id: T8s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 110.50617070244834
- id: T16s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 135.63353277468676
- id: T32s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 173.7364390627382
- id: T48s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 216.34375276137317
