# The best design of optimisation study optimize_payload (evaluation 562, generation 18): lmax = 80.24013451690864.
# A design file: stewart ik|fk|workspace|show --design best.yaml
model: stewart
name: optimize_payload best
r1: 50.0
r2: 31.60849913235069
phi_deg: 29.890500575191442
theta_deg: 52.905434223245734
lmin: 42.72669677525492
lmax: 80.24013451690864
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
