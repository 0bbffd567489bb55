# The paper's Table 2 under the layout that reaches its figure: model 2 with
# each platform pair turned to β = 105° (platform_offset_deg 120) instead of
# the text's zig-zag (β = 45°, studies/table2.yaml). V = 107646 (−0.4 %);
# struts of neighbouring pairs meet at the home pose, so the figure holds
# only for struts of zero thickness, which is what the tables use.
schema: 1
name: table2_beta105
kind: workspace
design:
  preset: table2-beta105  # table2 with platform_offset_deg: 120
workspace:
  grid_step: 1.0
  theta_max_deg: 20
  theta_step_deg: 5
  azimuths: 12
  strut_diameter: 0
  certify: true           # proven bounds of V beside the grid count
  certify_gap: 0.01       # within 1 % at every level
output:
  dir: results/table2_beta105
  formats: [parquet, csv]
