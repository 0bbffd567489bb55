# The shortest struts that hold a task workspace: a cylinder of tool
# positions (radius 10, height 10, about z = 70) reachable with every tool
# direction up to 15°, with a stroke ratio of at most 2 (a practical
# actuator) and a Jacobian condition number of at most 1000 over the
# required poses (Table 1's worst over its whole workspace is 419). Without
# it the shortest struts sit where phi + theta = 120 deg: each platform joint
# above its base joint, an architecturally singular design (every pose
# singular), and the best designs near it have condition numbers near 10^4.
# The other parameters are the paper's Table 1 design.
schema: 1
name: optimize_short_struts
kind: optimize
design: {preset: table1}
search:
  r2: [10, 40]
  phi_deg: [10, 60]
  theta_deg: [10, 60]
  lmin: [30, 80]
  lmax: [60, 130]
objectives:
  - minimize: lmax
constraints:
  - required_coverage >= 1
  - stroke_ratio <= 2
  - condition_max_required <= 1000   # keep away from singular designs (below)
required_workspace: {shape: cylinder, center: [0, 0, 70], radius: 10, height: 10, step: 2, theta_max_deg: 15}
optimizer: {algorithm: auto, evaluations: 600, seed: 1}   # CMA-ES, population 4 + ⌊3 ln 5⌋ = 8, IPOP restarts
workspace: {grid_step: 2, theta_max_deg: 20}
output: {dir: results/optimize_short_struts, formats: [parquet, csv]}
