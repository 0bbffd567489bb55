#!/usr/bin/env python3
"""Ours against the reference optimisers at equal budgets.

Runs stewart's CMA-ES against pycma (Hansen's CMA-ES) and optuna's CMA-ES
sampler on single-objective design problems, and stewart's NSGA-II against
pymoo's on the Pareto study, several seeds each, every candidate evaluated
by the tool itself: ours through `stewart run` of the optimisation study,
the others through `stewart run` of a workspace study whose lock-step
sweep (`sweep: {zip: ...}`) holds one generation's candidates, with the same
design, required workspace and workspace settings, so the coverage, the
volume and the constraint values come from the same code. A violation is
the tool's: the shortfall over `|bound|` (at least 1), summed. The external
optimisers see a rank-preserving penalty: an infeasible candidate scores
1000 + its violation, after every feasible one (the objectives are below
1000). Prints, per problem and method, the median, best and worst over the
seeds of the best feasible objective (single objective) or of the
hypervolume of the feasible evaluations (Pareto).

    python3 -m pip install cma optuna pymoo
    cargo test --release --no-run
    python3 benches/optimizers/compare.py --seeds 5

Not part of the test suite (it takes minutes and needs those packages).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SEARCH = {"r2": (10.0, 40.0), "phi_deg": (10.0, 60.0), "theta_deg": (10.0, 60.0),
          "lmin": (30.0, 80.0), "lmax": (60.0, 130.0)}
CONSTRAINTS = [("required_coverage", ">=", 1.0), ("stroke_ratio", "<=", 2.0),
               ("condition_max_required", "<=", 1000.0)]
# The shipped Pareto study has no conditioning constraint.
PARETO_CONSTRAINTS = CONSTRAINTS[:2]


def constraints_of(problem: str) -> list:
    return PARETO_CONSTRAINTS if problem == "pareto" else CONSTRAINTS
SHORT_REQUIRED = ("{shape: cylinder, center: [0, 0, 70], radius: 10, height: 10, "
                  "step: 2, theta_max_deg: 15}")

# name -> (required workspace, extra constraints text, objectives, workspace settings)
PROBLEMS = {
    # The shipped study, studies/optimize_short_struts.yaml.
    "short_struts": dict(required=SHORT_REQUIRED, objectives=["lmax"],
                         workspace="{grid_step: 2, theta_max_deg: 20}"),
    # Held out: a box of positions with directions up to 10°.
    "box": dict(required="{shape: box, center: [0, 0, 68], size: [16, 12, 8], step: 2, "
                         "theta_max_deg: 10}",
                objectives=["lmax"], workspace="{grid_step: 2, theta_max_deg: 20}"),
    # Held out: a sphere of positions higher up, directions up to 20°.
    "sphere": dict(required="{shape: sphere, center: [0, 0, 75], radius: 6, step: 2, "
                            "theta_max_deg: 20}",
                   objectives=["lmax"], workspace="{grid_step: 2, theta_max_deg: 20}"),
    # The shipped Pareto study, studies/optimize_pareto.yaml.
    "pareto": dict(required=SHORT_REQUIRED, objectives=["lmax", "-volume"],
                   workspace="{grid_step: 2, theta_max_deg: 20}", reference=(130.0, 0.0)),
}

INFEASIBLE = 1000.0


def study_header(name: str, kind: str) -> str:
    return f"schema: 1\nname: {name}\nkind: {kind}\ndesign: {{preset: table1}}\n"


def optimize_study(problem: str, seed: int, evaluations: int, algorithm: str,
                   population: int | None) -> str:
    p = PROBLEMS[problem]
    lines = [study_header(f"{problem}_{algorithm}_{seed}", "optimize"), "search:\n"]
    lines += [f"  {k}: [{lo}, {hi}]\n" for k, (lo, hi) in SEARCH.items()]
    lines.append("objectives:\n")
    for o in p["objectives"]:
        lines.append(f"  - maximize: {o[1:]}\n" if o.startswith("-") else f"  - minimize: {o}\n")
    lines.append("constraints:\n")
    lines += [f"  - {m} {op} {b:g}\n" for m, op, b in constraints_of(problem)]
    lines.append(f"required_workspace: {p['required']}\n")
    opt = f"algorithm: {algorithm}, evaluations: {evaluations}, seed: {seed}"
    if population:
        opt += f", population: {population}"
    if "reference" in p:
        opt += f", reference: [{p['reference'][0]:g}, {p['reference'][1]:g}]"
    lines.append(f"optimizer: {{{opt}}}\n")
    lines.append(f"workspace: {p['workspace']}\n")
    lines.append("output: {pictures: false, formats: [csv]}\n")
    return "".join(lines)


def run_stewart(binary: str, text: str, work: Path, tag: str) -> Path:
    d = work / tag
    if d.exists():
        shutil.rmtree(d)
    d.mkdir(parents=True)
    (d / "study.yaml").write_text(text)
    subprocess.run([binary, "run", str(d / "study.yaml"), "--out", str(d / "out"),
                    "--progress", "none"], check=True, stdout=subprocess.DEVNULL)
    return d / "out"


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(v: str) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def violation(metrics: dict, constraints: list) -> float:
    total = 0.0
    for m, op, b in constraints:
        v = metrics.get(m, math.nan)
        if math.isnan(v):
            return math.inf
        gap = b - v if op == ">=" else v - b
        total += max(gap, 0.0) / max(abs(b), 1.0)
    return total


class Evaluator:
    """Evaluates candidates on the unit box with the tool: one workspace
    study per batch, its designs a lock-step sweep of the candidates."""

    def __init__(self, binary: str, problem: str, work: Path):
        self.binary, self.problem, self.work = binary, problem, work
        self.count = 0
        self.batches = 0
        self.log: list[tuple[list[float], float]] = []  # (objectives, violation)

    def values(self, u) -> dict:
        return {k: lo + min(max(float(x), 0.0), 1.0) * (hi - lo)
                for (k, (lo, hi)), x in zip(SEARCH.items(), u)}

    def __call__(self, us) -> list[tuple[list[float], float]]:
        p = PROBLEMS[self.problem]
        all_designs = [self.values(u) for u in us]
        # lmin > lmax cannot be built: an optimisation study makes it a row
        # with status error (violation ∞), a sweep refuses it up front.
        designs = [d for d in all_designs if d["lmin"] <= d["lmax"]]
        rows = self.run(designs) if designs else []
        it = iter(rows)
        result = []
        for d in all_designs:
            r = next(it) if d["lmin"] <= d["lmax"] else {"status": "error"}
            ok = r["status"] == "ok"
            m = {"required_coverage": num(r.get("required_coverage")) if ok else math.nan,
                 "stroke_ratio": d["lmax"] / d["lmin"],
                 "condition_max_required": num(r.get("condition_max_required")) if ok else math.nan,
                 "lmax": d["lmax"],
                 "volume": num(r.get("volume")) if ok else math.nan}
            objs = [-m[o[1:]] if o.startswith("-") else m[o] for o in p["objectives"]]
            viol = violation(m, constraints_of(self.problem)) if ok else math.inf
            if any(math.isnan(o) for o in objs):
                viol = math.inf
            result.append((objs, viol))
        self.count += len(result)
        self.log.extend(result)
        return result

    def run(self, designs: list[dict]) -> list[dict]:
        p = PROBLEMS[self.problem]
        text = study_header(f"{self.problem}_eval", "workspace")
        text += "sweep:\n  zip:\n"
        for k in SEARCH:
            text += f"    {k}: [{', '.join(repr(d[k]) for d in designs)}]\n"
        text += f"required_workspace: {p['required']}\n"
        ws = p["workspace"]
        if "-volume" not in p["objectives"]:
            # The volume is not used: a coarse grid (the coverage does not depend on it).
            ws = re.sub(r"grid_step: [0-9.]+", "grid_step: 20", ws)
        text += f"workspace: {ws}\noutput: {{pictures: false, formats: [csv]}}\n"
        self.batches += 1
        out = run_stewart(self.binary, text, self.work, "eval")
        rows = read_csv(out / "designs.csv")
        assert len(rows) == len(designs)
        return rows


def penalised(objs: list[float], viol: float) -> float:
    return objs[0] if viol == 0.0 else INFEASIBLE + min(viol, 1e9)


def best_feasible(log) -> float:
    vals = [o[0] for o, v in log if v == 0.0]
    return min(vals) if vals else math.inf


def hypervolume2(log, reference) -> float:
    """Exact hypervolume of the feasible points (minimised objectives)."""
    pts = sorted({tuple(o) for o, v in log if v == 0.0 and all(a < r for a, r in zip(o, reference))})
    hv, best_y = 0.0, reference[1]
    for x, y in pts:
        if y < best_y:
            hv += (reference[0] - x) * (best_y - y)
            best_y = y
    return hv


# --- the methods -----------------------------------------------------------------

def ours(binary, problem, seed, budget, work, population=None):
    algorithm = "nsga2" if problem == "pareto" else "cmaes"
    if problem == "pareto" and population is None:
        population = 30
    text = optimize_study(problem, seed, budget, algorithm, population)
    out = run_stewart(binary, text, work, "ours")
    log = []
    for r in read_csv(out / "evaluations.csv"):
        ok = r["status"] == "ok" and r["feasible"] == "true"
        objs = [num(r["lmax"])] + ([-num(r["volume"])] if problem == "pareto" else [])
        log.append((objs, 0.0 if ok else math.inf))
    return log


def pycma(binary, problem, seed, budget, work):
    import cma

    ev = Evaluator(binary, problem, work)
    n = len(SEARCH)
    es = cma.CMAEvolutionStrategy([0.5] * n, 0.3, {"bounds": [0, 1], "seed": seed + 1,
                                                   "verbose": -9})
    while ev.count < budget:
        xs = es.ask()
        left = budget - ev.count
        res = ev(xs[:left])
        if len(res) < len(xs):
            break
        es.tell(xs, [penalised(o, v) for o, v in res])
    return ev.log


def optuna_cma(binary, problem, seed, budget, work):
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    ev = Evaluator(binary, problem, work)
    n = len(SEARCH)
    sampler = optuna.samplers.CmaEsSampler(x0={f"x{i}": 0.5 for i in range(n)}, sigma0=0.3,
                                           seed=seed)
    study = optuna.create_study(sampler=sampler)
    popsize = 4 + math.floor(3 * math.log(n))
    while ev.count < budget:
        k = min(popsize, budget - ev.count)
        trials = [study.ask() for _ in range(k)]
        us = [[t.suggest_float(f"x{i}", 0.0, 1.0) for i in range(n)] for t in trials]
        for t, (o, v) in zip(trials, ev(us)):
            study.tell(t, penalised(o, v))
    return ev.log


def pymoo_nsga2(binary, problem, seed, budget, work, population=30):
    import numpy as np
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.evaluator import Evaluator as MooEvaluator
    from pymoo.core.problem import Problem
    from pymoo.problems.static import StaticProblem

    ev = Evaluator(binary, problem, work)
    n = len(SEARCH)
    prob = Problem(n_var=n, n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0)
    algo = NSGA2(pop_size=population)
    algo.setup(prob, termination=("n_evals", budget), seed=seed, verbose=False)
    while ev.count < budget:
        pop = algo.ask()
        xs = pop.get("X")[: budget - ev.count]
        res = ev(xs)
        if len(res) < len(pop):
            break
        F = np.array([o for o, _ in res])
        G = np.array([[min(v, 1e9)] for _, v in res])
        F[~np.isfinite(F)] = 1e9
        MooEvaluator().eval(StaticProblem(prob, F=F, G=G), pop)
        algo.tell(infills=pop)
    return ev.log


METHODS = {"ours": ours, "pycma": pycma, "optuna_cma": optuna_cma, "pymoo_nsga2": pymoo_nsga2}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", default=os.environ.get("STEWART_BIN",
                                                   str(ROOT / "target/release/stewart")))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--evaluations", type=int, default=600)
    ap.add_argument("--problems", default="short_struts,box,sphere,pareto")
    ap.add_argument("--methods", default="ours,pycma,optuna_cma,pymoo_nsga2")
    ap.add_argument("--population", type=int, help="ours: the population (default: the study's default)")
    ap.add_argument("--work", help="scratch directory (default: a temporary one)")
    args = ap.parse_args()
    work = Path(args.work or tempfile.mkdtemp(prefix="stewart-optim-"))
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    print(f"{args.evaluations} evaluations, seeds {seeds[0]}..{seeds[-1]}")
    print(f"{'problem':<14}{'method':<14}{'median':>12}{'best':>12}{'worst':>12}  per seed")
    for problem in args.problems.split(","):
        pareto = problem == "pareto"
        for method in args.methods.split(","):
            if (method == "pymoo_nsga2") != pareto and method != "ours":
                continue
            scores = []
            for seed in seeds:
                kw = {"population": args.population} if method == "ours" and args.population else {}
                log = METHODS[method](args.bin, problem, seed, args.evaluations,
                                      work / problem / method / str(seed), **kw)
                assert len(log) == args.evaluations, (method, len(log))
                scores.append(hypervolume2(log, PROBLEMS[problem]["reference"]) if pareto
                              else best_feasible(log))
            # Lower is better for a best objective, higher for a hypervolume.
            best, worst = (max(scores), min(scores)) if pareto else (min(scores), max(scores))
            fmt = (lambda v: f"{v:.4g}") if pareto else (lambda v: f"{v:.3f}")
            print(f"{problem:<14}{method:<14}{fmt(statistics.median(scores)):>12}"
                  f"{fmt(best):>12}{fmt(worst):>12}  {' '.join(fmt(s) for s in scores)}",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
