# The best design of optimisation study optimize_pareto_grid (evaluation 31, generation 0): lmax = 95, volume = 61072.
# A design file: stewart ik|fk|workspace|show --design best.yaml
model: stewart
name: optimize_pareto_grid best
r1: 50.0
r2: 10.0
phi_deg: 10.0
theta_deg: 60.0
lmin: 55.0
lmax: 95.0
psi_deg: 45.0
l_tool: 10.0
