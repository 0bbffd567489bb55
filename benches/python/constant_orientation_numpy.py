"""The constant-orientation workspace (vartheta_max = 0) of Table 1 counted by a
vectorised NumPy implementation, written independently of the Rust code,
against `stewart workspace --theta-max 0` on the same grid in the same run.

NumPy: the whole grid box of the tool (the R = I lens box, one node of
padding), slabs of x in chunks, every constraint the tool checks at R = I
with no strut diameter: strut lengths in [lmin, lmax], both joint cones
(home-strut axes, psi = 45 degrees), the platform joints above the base plane
(z = 0). The strut vectors are separable in x, y and z, so each term is
formed once per axis and broadcast (the fastest NumPy formulation found).

Usage: python3 benches/python/constant_orientation_numpy.py [--step 0.25]
    [--bin target/release/stewart] [--repeat 3]
Prints both counts (they must be equal), both times (the best of the
repeats: the NumPy count, and the whole `stewart` process, wall time) and
the ratio NumPy / stewart.
"""
import argparse
import json
import math
import os
import subprocess
import time

import numpy as np

R1, R2, PHI, THETA, LMIN, LMAX, PSI, LTOOL = 50.0, 25.0, 30.0, 30.0, 50.0, 90.0, 45.0, 10.0


def circle(r, deg, z):
    a = np.radians(deg)
    return np.array([r * np.cos(a), r * np.sin(a), z])


def design():
    """Base joints, platform joints (platform frame, tool at the origin),
    home-strut joint axes (the platform is level at home, so the platform
    axes equal the base axes)."""
    base, plat = [], []
    for k in range(3):
        c = 120.0 * k
        base += [circle(R1, c - PHI / 2, 0.0), circle(R1, c + PHI / 2, 0.0)]
        plat += [circle(R2, c - 60 + THETA / 2, -LTOOL), circle(R2, c + 60 - THETA / 2, -LTOOL)]
    base, plat = np.array(base), np.array(plat)
    mid = 0.5 * (LMIN + LMAX)
    h = np.linalg.norm(plat[:, :2] - base[:, :2], axis=1)
    z_home = np.mean(base[:, 2] - plat[:, 2] + np.sqrt(mid * mid - h * h))
    w = plat + np.array([0, 0, z_home]) - base
    axes = w / np.linalg.norm(w, axis=1, keepdims=True)
    return base, plat, axes


def grid(base, plat, step):
    """The tool's grid box: the R = I translation-workspace box, one node
    of padding, node indices floor/ceil of the ends over the step."""
    c = base - plat
    lo = (c - LMAX).max(axis=0) - step
    hi = (c + LMAX).min(axis=0) + step
    return [np.arange(math.floor(lo[i] / step), math.ceil(hi[i] / step) + 1) * step for i in range(3)]


def numpy_count(step, chunk=8):
    base, plat, axes = design()
    xs, ys, zs = grid(base, plat, step)
    c2 = math.cos(math.radians(PSI)) ** 2
    lmin2, lmax2 = LMIN * LMIN, LMAX * LMAX
    # The base plane: every platform joint's z at least 0.
    zs_ok = np.all(zs[:, None] + plat[None, :, 2] >= 0.0, axis=1)
    total = 0
    for i0 in range(0, len(xs), chunk):
        x = xs[i0:i0 + chunk][:, None, None]
        ok = np.broadcast_to(zs_ok[None, None, :], (len(x), len(ys), len(zs))).copy()
        for i in range(6):
            wx = x + (plat[i, 0] - base[i, 0])
            wy = (ys + (plat[i, 1] - base[i, 1]))[None, :, None]
            wz = (zs + (plat[i, 2] - base[i, 2]))[None, None, :]
            l2 = (wx * wx + wy * wy) + wz * wz
            ok &= (l2 >= lmin2) & (l2 <= lmax2)
            n = axes[i]
            cb = (wx * n[0] + wy * n[1]) + wz * n[2]
            ok &= (cb >= 0.0) & (cb * cb >= l2 * c2)
        total += int(np.count_nonzero(ok))
    return total, len(xs) * len(ys) * len(zs)


def tool_count(binary, step):
    out = subprocess.run(
        [binary, "workspace", "--preset", "table1", "--theta-max", "0",
         "--grid-step", str(step), "--json", "--max-points", "10000000000"],
        check=True, capture_output=True, text=True,
    ).stdout
    j = json.loads(out)
    # V = count * step^3, exact for a step that is a power of two.
    return round(j["volume"] / step**3), int(j["grid_points"])


def best_of(repeat, f):
    best, value = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        value = f()
        best = min(best, time.perf_counter() - t0)
    return best, value


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser()
    ap.add_argument("--step", type=float, default=0.25)
    ap.add_argument("--bin", default=os.path.join(here, "..", "..", "target", "release", "stewart"))
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    t_np, (n_np, g_np) = best_of(a.repeat, lambda: numpy_count(a.step))
    t_tool, (n_tool, g_tool) = best_of(a.repeat, lambda: tool_count(a.bin, a.step))
    print(f"grid step {a.step}: {g_np} grid points (stewart {g_tool})")
    print(f"numpy   count {n_np}  {t_np:.3f} s  ({g_np / t_np / 1e6:.1f} M points/s)")
    print(f"stewart count {n_tool}  {t_tool:.3f} s  ({g_tool / t_tool / 1e6:.1f} M points/s, whole process)")
    print(f"counts equal: {n_np == n_tool and g_np == g_tool}")
    print(f"ratio numpy / stewart: {t_np / t_tool:.1f}x")
    if n_np != n_tool or g_np != g_tool:
        raise SystemExit("the counts differ")


if __name__ == "__main__":
    main()
