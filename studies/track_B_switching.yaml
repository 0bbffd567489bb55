# Paper Fig. 5, the equivalent trajectory: on a tool-above design (not the
# tracking design: its joint cones would not hold movement B) Newton-Raphson
# on F3 without a predictor jumps to another assembly mode and back during
# movement B; the eq. 15 predictors keep it on the true branch.
schema: 1
name: track_B_switching
kind: track
design:
  model: stewart
  name: tool-above
  r1: 6
  r2: 3
  phi_deg: 20
  theta_deg: 60
  lmin: 5
  lmax: 20
  psi_deg: 90
  l_tool: 2
track:
  trajectories: [B]
  speeds: [1]
  predictors: [none, linear, damped, midpoint]
  modes_every: 1             # all assembly modes at every 2 ms sample (the margin plot)
output:
  dir: results/track_B_switching
