# The best design of optimisation study optimize_short_struts (evaluation 589, generation 73): lmax = 78.37775384607136.
# A design file: stewart ik|fk|workspace|show --design best.yaml
model: stewart
name: optimize_short_struts best
r1: 50.0
r2: 36.584151442327936
phi_deg: 48.17135451907019
theta_deg: 60.0
lmin: 39.50433729832906
lmax: 78.37775384607136
psi_deg: 45.0
l_tool: 10.0
