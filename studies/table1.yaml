# The paper's Table 1: model 1 (Stewart platform), V = 30099.
schema: 1
name: table1
kind: workspace
design:
  preset: table1          # r1 50, r2 25, phi 30°, theta 30°, lmin 50, lmax 90, psi 45°, l_tool 10
workspace:
  grid_step: 1.0
  theta_max_deg: 20
  theta_step_deg: 5
  azimuths: 12
  strut_diameter: 0
  certify: true           # proven bounds of V beside the grid count
  certify_gap: 0.01       # within 1 % at every level
output:
  dir: results/table1
  formats: [parquet, csv]
