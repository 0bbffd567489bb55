# The same-budget full-factorial grid of optimize_pareto.yaml (the baseline the
# optimiser must beat): the same search, objectives, constraints and
# required workspace, algorithm: grid.
# Short struts against a large workspace: the Pareto front of the longest
# strut (minimised) and the workspace volume V(20°) on a 2-unit grid
# (maximised), for designs that hold the task cylinder of
# optimize_short_struts.yaml with every tool direction up to 15°.
schema: 1
name: optimize_pareto_grid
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
  - maximize: volume
constraints:
  - required_coverage >= 1
  - stroke_ratio <= 2
required_workspace: {shape: cylinder, center: [0, 0, 70], radius: 10, height: 10, step: 2, theta_max_deg: 15}
optimizer: {algorithm: grid, evaluations: 600, population: 30, seed: 1, reference: [130, 0]}
workspace: {grid_step: 2, theta_max_deg: 20}
output: {dir: results/optimize_pareto_grid, formats: [parquet, csv]}
