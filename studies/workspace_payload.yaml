# The datasheet figures over the grid workspace of a small sweep: the Table 1
# design carrying the payload of examples/payload.yaml (20 kg at 15 mm above
# the tool point, process loads up to 100 N and 5 N·m, 50 N/µm actuators of
# 500 N, 50 mm/s and 0.5 µm resolution), with platform radius r2 swept. The
# designs table gains the worst of each figure over the workspace at ϑmax
# (force_worst_max_n, stiffness_min_n_per_um, deflection_max_um,
# pose_error_max_um, payload_max_kg, …), and with the tool twist (10 mm/s,
# 5 deg/s, each of any direction) the largest actuator speed it needs,
# strut_speed_max_mm_s; each design's pictures gain the section coloured by
# the worst-case actuator force, section_x0_force_worst_max_n.png.
schema: 1
name: workspace_payload
kind: workspace
design:
  preset: table1
  units: {length: mm}
  load:
    mass_kg: 20
    com: [0, 0, 15]
    force_n: 100
    moment_n_m: 5
  actuators:
    stiffness_n_per_um: 50
    max_force_n: 500
    max_speed_mm_s: 50
    resolution_um: 0.5
sweep:
  product:
    r2: [20, 25, 30]
workspace:
  grid_step: 4
  theta_max_deg: 20
  theta_step_deg: 5
  azimuths: 12
  statics: true
  statics_twist: {speed_mm_s: 10, rate_deg_s: 5}
  color_by: force_worst_max
output:
  dir: results/workspace_payload
  formats: [parquet, csv]
