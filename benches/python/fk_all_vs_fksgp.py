"""Every assembly mode: ``stewart.fk_all`` against fkSGP's Python solver, in one run.

fkSGP (E. Martyushev, "Forward kinematics of a general Stewart–Gough
platform by elimination templates", Mech. Mach. Theory 215 (2025) 106170)
solves the general 6-6 platform with one elimination template and a
generalised eigenvalue problem (``solver66``, NumPy and SciPy). It is not
part of this repository and nothing is fetched at run time; get it with

    git clone https://github.com/martyushev/fkSGP
    git -C fkSGP checkout 8bd29e5781c8cb3eb16946d58a13cf554276dc9d

(the commit measured in benches/README.md) and run

    python3 benches/python/fk_all_vs_fksgp.py path/to/fkSGP [--quick]

Both solvers get the same instances: Dietmaier's design with 40 real
assembly modes (the instance fkSGP ships as ``sgpType = 100``), seeded
random general 6-6 designs and semi-planar ones (planar base) at a random
pose, with fkSGP's conventions (first base and platform joint at the
origin; squared lengths to fkSGP, lengths to stewart). For each the script
prints the best time of one call of each solver over the repeats, their
ratio, and the real-mode counts: fkSGP's real solutions (imaginary parts
within 1e-8 of the largest component, leg-length error within 1e-6 of the
design's size) and stewart's, with how many of fkSGP's stewart found
(same translation to 1e-6). stewart is timed twice: a prepared design (the
design's start solutions are cached after its first call, as in a study
that solves one design many times) and a new design (a fresh design every
call, so the preparation is in the time).

``--quick`` runs fewer repeats (a smoke test, not a measurement).
"""

import argparse
import importlib
import pathlib
import sys
import time
import types

import numpy as np

import stewart

# Dietmaier's instance with 40 real assembly modes, as fkSGP ships it
# (genSGP.py, sgpType 100): base joints, platform joints, strut lengths.
DIETMAIER_BASE = [
    [0, 0, 0],
    [1.107915, 0, 0],
    [0.549094, 0.756063, 0],
    [0.735077, -0.223935, 0.525991],
    [0.514188, -0.526063, -0.368418],
    [0.590473, 0.094733, -0.205018],
]
DIETMAIER_PLATFORM = [
    [0, 0, 0],
    [0.542805, 0, 0],
    [0.956919, -0.528915, 0],
    [0.665885, -0.353482, 1.402538],
    [0.478359, 1.158742, 0.107672],
    [-0.137087, -0.235121, 0.353913],
]
DIETMAIER_LENGTHS = [1, 0.645275, 1.086284, 1.503439, 1.281933, 0.771071]


def load_fksgp(root):
    """fkSGP's ``solver66`` from a checkout, without running its package
    ``__init__`` (which imports its demo)."""
    src = pathlib.Path(root) / "python"
    if not (src / "solver66.py").is_file():
        sys.exit(f"fkSGP checkout: {src / 'solver66.py'} not found (see the docstring)")
    pkg = types.ModuleType("fksgp")
    pkg.__path__ = [str(src)]
    sys.modules["fksgp"] = pkg
    return importlib.import_module("fksgp.solver66").solver66


def rotation(rng):
    """A random rotation (Cayley transform of a normal vector, as fkSGP's demo)."""
    p = rng.standard_normal(3)
    t = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    return np.linalg.solve(np.eye(3) - t, np.eye(3) + t).T


def instances(rng, count):
    """(name, base, platform, lengths) of every instance."""
    out = [("Dietmaier 40 real", np.array(DIETMAIER_BASE, float),
            np.array(DIETMAIER_PLATFORM, float), np.array(DIETMAIER_LENGTHS))]
    for kind in ("general 6-6", "semi-planar 6P-6"):
        for k in range(count):
            base = np.vstack([np.zeros((1, 3)), 4 * rng.random((5, 3)) - 2])
            plat = np.vstack([np.zeros((1, 3)), 4 * rng.random((5, 3)) - 2])
            if kind.startswith("semi"):
                base[:, 2] = 0
            r, t = rotation(rng), rng.standard_normal(3)
            q = np.linalg.norm(plat @ r.T + t - base, axis=1)
            out.append((f"{kind} #{k + 1}", base, plat, q))
    return out


def design_of(base, plat):
    return stewart.Design.explicit(plat, base_joints=base, lmin=1e-6, lmax=1e6)


def best_time(f, repeats):
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


def fksgp_real(solver, base, plat, q):
    """fkSGP's real solutions (translations) and their largest leg-length error."""
    rt, _ = solver(base, plat, q * q, 0)
    size = max(np.abs(base).max(), np.abs(plat).max(), 1.0)
    real = []
    for m in rt:
        if np.abs(m.imag).max() > 1e-8 * np.abs(m).max():
            continue
        r, t = m[:, :3].real, m[:, 3].real
        err = np.abs(np.linalg.norm(plat @ r.T + t - base, axis=1) - q).max()
        if err <= 1e-6 * size:
            real.append(t)
    return real


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("fksgp", help="path of a local fkSGP checkout")
    ap.add_argument("--quick", action="store_true", help="fewer repeats (smoke test)")
    args = ap.parse_args()
    solver = load_fksgp(args.fksgp)
    repeats = 3 if args.quick else 20
    rng = np.random.default_rng(2025)
    np.random.seed(2025)  # fkSGP draws its random rotations from here
    cases = instances(rng, 2 if args.quick else 4)
    print(f"{'instance':<20} {'fkSGP':>9} {'prepared':>9} {'ratio':>6} {'new':>9} {'ratio':>6}"
          f"  real modes fkSGP / stewart (fkSGP's found)")
    ratios_p, ratios_n = [], []
    for name, base, plat, q in cases:
        t_f = best_time(lambda: solver(base, plat, q * q, 1), repeats)
        d = design_of(base, plat)
        res = stewart.fk_all(d, q)  # prepares the design (cached)
        t_p = best_time(lambda: stewart.fk_all(d, q), repeats)
        # A new design every call: the same joints moved by a different
        # tiny offset (a new cache key, the same modes up to the offset).
        fresh = [design_of(base + 1e-9 * (k + 1), plat) for k in range(repeats)]
        it = iter(fresh)
        t_n = best_time(lambda: stewart.fk_all(next(it), q), repeats)
        real_f = fksgp_real(solver, base, plat, q)
        ts = np.asarray(res["poses"])[:, :3] if res["real"] else np.zeros((0, 3))
        size = max(np.abs(base).max(), np.abs(plat).max(), 1.0)
        found = sum(any(np.linalg.norm(ts - t, axis=1) <= 1e-6 * size) for t in real_f)
        ratios_p.append(t_f / t_p)
        ratios_n.append(t_f / t_n)
        print(f"{name:<20} {t_f * 1e3:7.2f}ms {t_p * 1e3:7.3f}ms {t_f / t_p:5.1f}x"
              f" {t_n * 1e3:7.3f}ms {t_f / t_n:5.1f}x  {len(real_f):2d} / {res['real']:2d} ({found})"
              + ("" if res["complete"] else "  stewart: incomplete"))
    gm = lambda v: float(np.exp(np.mean(np.log(v))))
    print(f"geometric mean of the ratios: prepared {gm(ratios_p):.1f}x, new design {gm(ratios_n):.1f}x")


if __name__ == "__main__":
    main()
