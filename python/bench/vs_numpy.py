"""The Python package against NumPy, side by side in one run:

* batch IK of 1 M poses: ``stewart.lengths`` (and ``stewart.ik`` with every
  constraint) against the vectorised NumPy batch of the same formula
  (``benches/numpy_ik.py``), with the largest difference of the lengths;
* FK tracking of 10 000 samples of a smooth path: ``stewart.fk`` (Newton-
  Raphson, each sample from the last) against a NumPy Newton with the
  analytic Jacobian, from the same starts, with both results' errors.

    python3 python/bench/vs_numpy.py [--poses 1000000] [--samples 10000]

Times are medians of repeated runs (7 for IK, 15 for the lengths, 3 for
FK). A fresh (n, 6) output array costs its page faults (about 4 ms for
1 M poses here, varying from run to run); ``out=`` writes into a reused one.
"""

import argparse
import importlib.util
import pathlib
import time

import numpy as np

import stewart

REPO = pathlib.Path(__file__).resolve().parents[2]


def _numpy_ik():
    spec = importlib.util.spec_from_file_location("numpy_ik", REPO / "benches" / "numpy_ik.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def median_time(f, runs):
    times = []
    out = None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def rotation(rpy_deg):
    a, b, g = np.radians(rpy_deg)
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rz = np.array([[cg, -sg, 0], [sg, cg, 0], [0, 0, 1]])
    drx = np.array([[0, 0, 0], [0, -sa, -ca], [0, ca, -sa]])
    dry = np.array([[-sb, 0, cb], [0, 0, 0], [-cb, 0, -sb]])
    drz = np.array([[-sg, -cg, 0], [cg, -sg, 0], [0, 0, 0]])
    return rz @ ry @ rx, (rz @ ry @ drx, rz @ dry @ rx, drz @ ry @ rx)


def numpy_newton(base, plat, q, guess, tol=1e-12, max_iter=50):
    """Newton-Raphson on f_i = |t + R p_i - b_i|^2 - q_i^2 with the analytic
    Jacobian (angles in degrees, Jacobian columns per radian)."""
    x = np.array(guess, dtype=float)
    for it in range(1, max_iter + 1):
        r, dr = rotation(x[3:])
        w = x[:3] + plat @ r.T - base
        f = (w * w).sum(axis=1) - q * q
        jac = np.empty((6, 6))
        jac[:, :3] = 2 * w
        for k in range(3):
            jac[:, 3 + k] = 2 * (w * (plat @ dr[k].T)).sum(axis=1)
        step = np.linalg.solve(jac, -f)
        x[:3] += step[:3]
        x[3:] += np.degrees(step[3:])
        if np.abs(step).max() < tol:
            return x, it
    return x, max_iter


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--poses", type=int, default=1_000_000)
    ap.add_argument("--samples", type=int, default=10_000)
    a = ap.parse_args()

    d = stewart.Design.preset("table1")
    ref = _numpy_ik()
    base, plat = ref.table1_joints()
    poses = ref.path(a.poses)

    t_np, l_np = median_time(lambda: ref.lengths(poses, base, plat), 7)
    t_st, l_st = median_time(lambda: stewart.lengths(d, poses), 15)
    out = np.empty_like(l_st)
    t_out, _ = median_time(lambda: stewart.lengths(d, poses, out=out), 15)
    t_ik, r = median_time(lambda: stewart.ik(d, poses), 7)
    n = len(poses)
    print(f"batch IK, {n} poses (median of 7, 15 for lengths):")
    print(f"  numpy                   {t_np * 1e3:8.1f} ms  {t_np / n * 1e9:6.1f} ns/pose")
    print(f"  stewart.lengths         {t_st * 1e3:8.1f} ms  {t_st / n * 1e9:6.1f} ns/pose  {t_np / t_st:5.1f}x numpy")
    print(f"  stewart.lengths(out=)   {t_out * 1e3:8.1f} ms  {t_out / n * 1e9:6.1f} ns/pose  {t_np / t_out:5.1f}x numpy"
          "  (into a reused array: no fresh pages)")
    print(f"  stewart.ik              {t_ik * 1e3:8.1f} ms  {t_ik / n * 1e9:6.1f} ns/pose  {t_np / t_ik:5.1f}x numpy"
          f"  (every constraint; {int(r.reachable.sum())} reachable)")
    print(f"  max |numpy - stewart| = {np.abs(l_np - l_st).max():.3e}")

    m = a.samples
    path = ref.path(m)
    q = stewart.lengths(d, path)
    t_fk, f = median_time(lambda: stewart.fk(d, q, guess=path[0]), 3)

    def numpy_track():
        out = np.empty_like(path)
        x = path[0]
        for k in range(m):
            x, _ = numpy_newton(base, plat, q[k], x)
            out[k] = x
        return out

    t_nn, p_nn = median_time(numpy_track, 3)
    print(f"FK tracking, {m} samples, each from the last (median of 3):")
    print(f"  numpy Newton            {t_nn * 1e3:8.1f} ms  {t_nn / m * 1e6:7.2f} us/solve  max pose error {np.abs(p_nn - path).max():.1e}")
    print(f"  stewart.fk              {t_fk * 1e3:8.1f} ms  {t_fk / m * 1e6:7.2f} us/solve  max pose error {np.abs(f.poses - path).max():.1e}"
          f"  {t_nn / t_fk:5.0f}x numpy  ({int(f.converged.sum())} converged)")


if __name__ == "__main__":
    main()
