# A small optimisation for the cluster test (deploy/slurm/one-node-cluster-test.sh):
# CMA-ES, 24 evaluations in three generations of 8, the task cylinder of
# studies/optimize_short_struts.yaml on a coarse grid. The same commands run
# the shipped optimisations.
schema: 1
name: optimize_cluster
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
required_workspace: {shape: cylinder, center: [0, 0, 70], radius: 10, height: 10, step: 2, theta_max_deg: 15}
optimizer: {algorithm: cmaes, evaluations: 24, seed: 1}
workspace: {grid_step: 4, theta_max_deg: 15}
output: {pictures: false, formats: [csv, parquet]}
