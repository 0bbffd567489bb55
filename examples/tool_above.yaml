# The tool-above design of studies/track_B_switching.yaml: on movement B
# Newton-Raphson without a predictor jumps to another assembly mode and
# back (paper Fig. 5). Used with examples/movement_B.csv:
#   stewart ik --design examples/tool_above.yaml --poses examples/movement_B.csv --out B_lengths.csv
#   stewart fk --design examples/tool_above.yaml --lengths-file B_lengths.csv --out B_replay.csv \
#       --guess 0,2.2,8,0,5,-19.887264955020488 --predictor linear --modes-every 1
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
