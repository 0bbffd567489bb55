"""What one call from Python costs, against the work it does, in one run.

For ``stewart.lengths``, ``stewart.ik``, ``stewart.fk`` and ``stewart.fk_all``
(Table 1 design, the path of ``benches/batch.rs``), the time of one call of
one pose of shape (6,) and of (n, 6) arrays of 1, 10, 1000 and 10^6 poses (``fk``: sets of lengths, each solved from the
last; ``fk_all`` takes one set per call, so its sizes are loops of that many
calls, 10^6 left out: about 0.5 ms a call), and from the same run:

* the work: the marginal cost of one more pose, the slope between the
  calls of 10 and 1000 poses (both run on the calling thread);
* the overhead: one pose's call less that work, and their ratio;
* the floor: the cheapest call into the extension (a property of a
  ``Design``), against which no call can be cheaper.

Then batch IK of 10^6 poses into a reused array, ``stewart.lengths(d, poses,
out=a)``, against the fastest NumPy forms of the same formula written here
(whole-column arithmetic as ``benches/numpy_ik.py``, the same with every
temporary reused through ``out=``, and the same in cache-sized blocks), each
the best of its runs, with the largest difference of the lengths, and the
memory floor: a copy of the poses into a reused array on two threads, which
moves as many bytes as batch IK into a reused array and computes nothing.

    python3 benches/python/call_cost.py [--quick]

``--quick`` runs fewer repeats (a smoke test, not a measurement).
"""

import argparse
import importlib.util
import pathlib
import threading
import time

import numpy as np

import stewart

REPO = pathlib.Path(__file__).resolve().parents[2]


def _numpy_ik():
    spec = importlib.util.spec_from_file_location("numpy_ik", REPO / "benches" / "numpy_ik.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def per_call(f, budget_s, repeats):
    """The best over `repeats` rounds of the mean time of one call of `f`,
    each round as many calls as fit in `budget_s / repeats` (at least one):
    on a machine shared with other work the best round is the one least
    disturbed."""
    t0 = time.perf_counter()
    f()
    once = max(time.perf_counter() - t0, 1e-7)
    loops = max(1, int(budget_s / repeats / once))
    rounds = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(loops):
            f()
        rounds.append((time.perf_counter() - t0) / loops)
    return float(min(rounds))


def numpy_columns_reused(poses, base, plat, out, tmp):
    """The whole-column NumPy formula with every temporary reused (``out=``
    everywhere, nothing allocated per call): `tmp` is a dict of (n,) work
    arrays made once."""
    a, b, g = tmp["a"], tmp["b"], tmp["g"]
    np.multiply(poses[:, 3], np.pi / 180, out=a)
    np.multiply(poses[:, 4], np.pi / 180, out=b)
    np.multiply(poses[:, 5], np.pi / 180, out=g)
    sa, ca, sb, cb, sg, cg = (tmp[k] for k in ("sa", "ca", "sb", "cb", "sg", "cg"))
    np.sin(a, out=sa)
    np.cos(a, out=ca)
    np.sin(b, out=sb)
    np.cos(b, out=cb)
    np.sin(g, out=sg)
    np.cos(g, out=cg)
    r = tmp["r"]  # (9, n)
    t = tmp["t"]
    np.multiply(cg, cb, out=r[0])
    np.multiply(sb, sa, out=t)
    np.multiply(cg, t, out=r[1])
    np.multiply(sg, ca, out=a)
    np.subtract(r[1], a, out=r[1])
    np.multiply(sb, ca, out=b)
    np.multiply(cg, b, out=r[2])
    np.multiply(sg, sa, out=g)
    np.add(r[2], g, out=r[2])
    np.multiply(sg, cb, out=r[3])
    np.multiply(sg, t, out=r[4])
    np.multiply(cg, ca, out=a)
    np.add(r[4], a, out=r[4])
    np.multiply(sg, b, out=r[5])
    np.multiply(cg, sa, out=g)
    np.subtract(r[5], g, out=r[5])
    np.negative(sb, out=r[6])
    np.multiply(cb, sa, out=r[7])
    np.multiply(cb, ca, out=r[8])
    x, y, z = poses[:, 0], poses[:, 1], poses[:, 2]
    w, acc = tmp["w"], tmp["acc"]
    for i in range(6):
        (px, py, pz), (bx, by, bz) = plat[i], base[i]
        acc.fill(0.0)
        for row, c in ((0, x), (3, y), (6, z)):
            np.multiply(r[row], px, out=w)
            np.multiply(r[row + 1], py, out=t)
            np.add(w, t, out=w)
            np.multiply(r[row + 2], pz, out=t)
            np.add(w, t, out=w)
            np.add(w, c, out=w)
            np.subtract(w, (bx, by, bz)[row // 3], out=w)
            np.multiply(w, w, out=w)
            np.add(acc, w, out=acc)
        np.sqrt(acc, out=out[:, i])
    return out


def numpy_work(n):
    keys = ("a", "b", "g", "sa", "ca", "sb", "cb", "sg", "cg", "t", "w", "acc")
    tmp = {k: np.empty(n) for k in keys}
    tmp["r"] = np.empty((9, n))
    return tmp


def numpy_blocked(poses, base, plat, out, tmp, block):
    """`numpy_columns_reused` a block of rows at a time, so that the
    temporaries stay in the cache."""
    for s in range(0, len(poses), block):
        e = min(s + block, len(poses))
        if e - s == block:
            numpy_columns_reused(poses[s:e], base, plat, out[s:e], tmp)
        else:
            numpy_columns_reused(poses[s:e], base, plat, out[s:e], numpy_work(e - s))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="few repeats: a smoke test")
    a = ap.parse_args()
    budget, repeats, big_runs = (0.05, 3, 3) if a.quick else (0.6, 7, 9)

    d = stewart.Design.preset("table1")
    ref = _numpy_ik()
    base, plat = ref.table1_joints()
    sizes = [1, 10, 1000, 10**6]
    poses = {n: ref.path(n) if n > 1 else ref.path(7)[3:4] for n in sizes}
    lens = {n: stewart.lengths(d, p) for n, p in poses.items()}
    outs = {n: np.empty((n, 6)) for n in sizes}
    one_pose, one_set = poses[1][0].copy(), lens[1][0].copy()

    floor = per_call(lambda: d.model, budget, repeats)
    calls = {
        "lengths": lambda n: (lambda: stewart.lengths(d, poses[n])),
        "lengths(out=)": lambda n: (lambda: stewart.lengths(d, poses[n], out=outs[n])),
        "ik": lambda n: (lambda: stewart.ik(d, poses[n])),
        "fk": lambda n: (lambda: stewart.fk(d, lens[n], guess=poses[n][0])),
    }
    print(f"per-call cost in microseconds (best of {repeats} rounds); floor: the cheapest call "
          f"into the extension (Design.model) {floor * 1e6:.3f} us")
    single = {
        "lengths": lambda: stewart.lengths(d, one_pose),
        "ik": lambda: stewart.ik(d, one_pose),
        "fk": lambda: stewart.fk(d, one_set, guess=one_pose),
    }
    print(f"{'call':14} {'(6,)':>8} {'1':>9} {'10':>9} {'1000':>10} {'10^6':>11}   {'work/pose':>10} "
          f"{'overhead':>9} {'1 pose / work':>13}")
    for name, make in calls.items():
        t = {}
        for n in sizes:
            t[n] = per_call(make(n), budget if n < 10**6 else 0.0, repeats if n < 10**6 else big_runs)
        t1 = f"{per_call(single[name], budget, repeats) * 1e6:8.3f}" if name in single else f"{'-':>8}"
        work = (t[1000] - t[10]) / 990
        over = t[1] - work
        print(f"{name:14} {t1} {t[1] * 1e6:9.3f} {t[10] * 1e6:9.3f} {t[1000] * 1e6:10.2f} {t[10**6] * 1e6:11.0f}"
              f"   {work * 1e9:7.1f} ns {over * 1e6:6.3f} us {t[1] / work:12.0f}x")
    # fk_all: one set of lengths a call; n calls over n different sets.
    t = {}
    for n in (1, 10, 1000):
        sets = lens[1000][:n] if n > 1 else lens[1]
        def loop(sets=sets):
            for q in sets:
                stewart.fk_all(d, q)
        t[n] = per_call(loop, budget * 4, repeats if n < 1000 else 3) / n
    print(f"{'fk_all':14} {t[1] * 1e6:9.1f} {t[10] * 1e6:9.1f} {t[1000] * 1e6:10.1f} {'-':>11}"
          "   (a loop of n calls, one set each; 10^6 calls would take minutes)")

    # Batch IK into a reused array against NumPy.
    n = 10**6
    p = poses[n]
    out = outs[n]
    tmp = numpy_work(n)
    tmp_block = numpy_work(4096)
    forms = {
        "numpy, whole columns (benches/numpy_ik.py)": lambda: ref.lengths(p, base, plat),
        "numpy, whole columns, temporaries reused": lambda: numpy_columns_reused(p, base, plat, np.empty((n, 6)), tmp),
        "numpy, blocks of 4096 rows, reused": lambda: numpy_blocked(p, base, plat, np.empty((n, 6)), tmp_block, 4096),
    }
    times = {}
    results = {}
    for name, f in forms.items():
        results[name] = f()
        times[name] = per_call(f, 0.0, big_runs if not a.quick else 1)
    t_st = per_call(lambda: stewart.lengths(d, p, out=out), 0.0, 3 * big_runs)
    # The memory floor: copying the poses into a reused array of the same
    # shape on two threads moves what batch IK into a reused array must
    # (48 bytes read and 48 written a pose) and computes nothing.
    copy = np.empty_like(p)
    half = n // 2

    def copy_two_threads():
        t = threading.Thread(target=np.copyto, args=(copy[half:], p[half:]))
        t.start()
        np.copyto(copy[:half], p[:half])
        t.join()

    t_copy = per_call(copy_two_threads, 0.0, 3 * big_runs)
    fastest = min(times, key=times.get)
    print(f"\nbatch IK, {n} poses, best of {big_runs} runs ({3 * big_runs} for stewart):")
    for name, t in times.items():
        diff = np.abs(results[name] - out).max()
        print(f"  {name:44} {t * 1e3:8.1f} ms  {t / n * 1e9:6.1f} ns/pose  max |diff| {diff:.1e}")
    print(f"  {'stewart.lengths(d, poses, out=a)':44} {t_st * 1e3:8.2f} ms  {t_st / n * 1e9:6.2f} ns/pose"
          f"  {times[fastest] / t_st:5.1f}x the fastest numpy form")
    print(f"  {'copy of the poses, 2 threads (memory floor)':44} {t_copy * 1e3:8.2f} ms  {t_copy / n * 1e9:6.2f} ns/pose"
          f"  {times[fastest] / t_copy:5.1f}x the fastest numpy form: no batch IK into a reused array can beat it")


if __name__ == "__main__":
    main()
