# The best design of optimisation study optimize_pareto (evaluation 446, generation 14): lmax = 94.70461429243372, volume = 73152.
# A design file: stewart ik|fk|workspace|show --design best.yaml
model: stewart
name: optimize_pareto best
r1: 50.0
r2: 10.11851254828868
phi_deg: 58.18679983501015
theta_deg: 57.27964057002305
lmin: 48.01852061159599
lmax: 94.70461429243372
psi_deg: 45.0
l_tool: 10.0
