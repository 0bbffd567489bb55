# The best design of optimisation study optimize_short_struts (evaluation 520, generation 65): lmax = 78.1967548948233.
# A design file: stewart ik|fk|workspace|show --design best.yaml
model: stewart
name: optimize_short_struts best
r1: 50.0
r2: 40.0
phi_deg: 59.65139803223823
theta_deg: 50.61273305650553
lmin: 44.19411198559061
lmax: 78.1967548948233
psi_deg: 45.0
l_tool: 10.0
