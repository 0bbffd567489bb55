# The best design of optimisation study optimize_payload (evaluation 588, generation 19): lmax = 81.2439517112804.
# A design file: stewart ik|fk|workspace|show --design best.yaml
model: stewart
name: optimize_payload best
r1: 50.0
r2: 26.766357792499246
phi_deg: 60.0
theta_deg: 12.993369831385975
lmin: 44.104081330540716
lmax: 81.2439517112804
psi_deg: 45.0
l_tool: 10.0
units:
  length: mm
load:
  mass_kg: 20.0
  com:
  - 0.0
  - 0.0
  - 15.0
  force_n: 100.0
  moment_n_m: 5.0
actuators:
  stiffness_n_per_um: 50.0
  max_force_n: 500.0
