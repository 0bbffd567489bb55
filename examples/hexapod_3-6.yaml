# A 3-6 hexapod: the Table 1 design with φ = 0, so the two struts of each
# base pair share one base joint (three base joints, six platform joints).
# Such a platform has 16 assembly modes for generic lengths; at the pose
# x=3 y=-2 z=72 roll=2 pitch=-1 yaw=5 all 16 are real:
#   stewart ik --design examples/hexapod_3-6.yaml --pose 3,-2,72,2,-1,5
#   stewart fk --all --design examples/hexapod_3-6.yaml --lengths ...
model: stewart
r1: 50
r2: 25
phi_deg: 0
theta_deg: 30
lmin: 50
lmax: 90
psi_deg: 45
l_tool: 10
