# The best design of optimisation study optimize_short_struts (evaluation 566, generation 18): lmax = 80.37655339235751.
# A design file: stewart ik|fk|workspace|show --design best.yaml
model: stewart
name: optimize_short_struts best
r1: 50.0
r2: 23.099441219047264
phi_deg: 46.07565826867966
theta_deg: 45.211441002362136
lmin: 48.96258899282992
lmax: 80.37655339235751
psi_deg: 45.0
l_tool: 10.0
