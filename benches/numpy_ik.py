"""Batch inverse kinematics in vectorised NumPy: the same formula as
`stewart ik --poses` (lengths l_i = |t + R p_i - b_i|, R = Rz(yaw) Ry(pitch)
Rx(roll), angles in degrees) for the Table 1 design, for 1 M poses of the
path of `benches/batch.rs`. Prints the median time of 7 runs and checks
the lengths against `stewart ik --poses` when given its output:

    python3 benches/numpy_ik.py [OUT.parquet from stewart ik --poses]
"""

import sys
import time

import numpy as np


def table1_joints():
    r1, r2, phi, theta, l_tool = 50.0, 25.0, 30.0, 30.0, 10.0
    base, plat = [], []
    for k in range(3):
        c = 120.0 * k
        for a in (c - phi / 2, c + phi / 2):
            base.append([r1 * np.cos(np.radians(a)), r1 * np.sin(np.radians(a)), 0.0])
        for a in (c - 60 + theta / 2, c + 60 - theta / 2):
            plat.append([r2 * np.cos(np.radians(a)), r2 * np.sin(np.radians(a)), -l_tool])
    return np.array(base), np.array(plat)


def path(n):
    t = np.arange(n) / n
    return np.stack(
        [
            5 * np.sin(7 * t),
            5 * np.cos(5 * t),
            70 + 3 * np.sin(3 * t),
            10 * np.sin(2 * t),
            8 * np.cos(4 * t),
            6 * t,
        ],
        axis=1,
    )


def lengths(poses, base, plat):
    """Per strut, whole-column arithmetic: the fastest of the NumPy forms
    tried (an einsum over (N, 3, 3) rotations and a batched matmul were
    1.7-2x slower)."""
    a, b, g = (np.radians(poses[:, k]) for k in (3, 4, 5))
    sa, ca, sb, cb, sg, cg = np.sin(a), np.cos(a), np.sin(b), np.cos(b), np.sin(g), np.cos(g)
    r00, r01, r02 = cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa
    r10, r11, r12 = sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa
    r20, r21, r22 = -sb, cb * sa, cb * ca
    x, y, z = poses[:, 0], poses[:, 1], poses[:, 2]
    out = np.empty((len(poses), 6))
    for i in range(6):
        (px, py, pz), (bx, by, bz) = plat[i], base[i]
        wx = r00 * px + r01 * py + r02 * pz + x - bx
        wy = r10 * px + r11 * py + r12 * pz + y - by
        wz = r20 * px + r21 * py + r22 * pz + z - bz
        out[:, i] = np.sqrt(wx * wx + wy * wy + wz * wz)
    return out


def main():
    base, plat = table1_joints()
    poses = path(1_000_000)
    times = []
    for _ in range(7):
        t0 = time.perf_counter()
        l = lengths(poses, base, plat)
        times.append(time.perf_counter() - t0)
    times.sort()
    print(f"numpy batch IK, 1M poses: median {times[3] * 1e3:.1f} ms ({times[3] * 1e3:.0f} ns per pose), best {times[0] * 1e3:.1f} ms")
    if len(sys.argv) > 1:
        import polars as pl

        d = pl.read_parquet(sys.argv[1])
        ours = d.select([f"l{i}" for i in range(1, 7)]).to_numpy()
        mine = lengths(d.select(["x", "y", "z", "roll", "pitch", "yaw"]).to_numpy(), base, plat)
        print(f"max |numpy - stewart| = {np.abs(ours - mine).max():.3e}")


if __name__ == "__main__":
    main()
