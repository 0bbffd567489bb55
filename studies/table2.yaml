# The paper's Table 2: model 2 (fixed struts on guideways), V = 108060.
schema: 1
name: table2
kind: workspace
design:
  preset: table2          # d 10, r11 75, r12 10, h 45, r2 10, l 70, theta 30°, psi 45°, l_tool 10
workspace:
  grid_step: 1.0
  theta_max_deg: 20
  theta_step_deg: 5
  azimuths: 12
  strut_diameter: 0
  certify: true           # proven bounds of V beside the grid count
  certify_gap: 0.01       # within 1 % at every level
output:
  dir: results/table2
  formats: [parquet, csv]
