# A 6-3 hexapod: the Table 1 design with θ = 0, so neighbouring struts of
# two base pairs share one platform joint (six base joints, three platform
# joints). 16 assembly modes for generic lengths, all real at the pose
# x=3 y=-2 z=72 roll=2 pitch=-1 yaw=5.
model: stewart
r1: 50
r2: 25
phi_deg: 30
theta_deg: 0
lmin: 50
lmax: 90
psi_deg: 45
l_tool: 10
