"""Benchmark: the converged fit beside the paper's GA fit, and the local solvers behind it.

In one run, on the same data (Boileau, Table 1) and the paper's own bounds (``fit.bounds``):

1. The whole fit: ``seatvib.fit.fit_paper`` (the paper's GA, config ``fit.ga``, SLSQP polish) against
   ``seatvib.fit.fit_converged`` (config ``fit.converged``): J1*, J2*, J3*, the refit's Eq 15 and
   the time of each, and the time ratio.
2. One objective (J3) from the same random starts: the batched Levenberg-Marquardt
   (``lm_batched``, all starts advance together, analytic Jacobian) against
   ``scipy.optimize.least_squares`` (trust-region reflective, the same analytic Jacobian, one
   start at a time) and CMA-ES (``cma``, population evaluated in one batched FRF call, the same
   number of merit evaluations as the LM used): the best J3 and the median J3 reached, and time.
3. The physical fit (``fit_converged`` with ``fit.physical``, the default refit) with 2 worker
   processes (the 2-core machine) and with 1, interleaved, and the ensemble
   (``seatvib.fit.ensemble``, config ``fit.ensemble``) around it: J reached and time, and the sum
   of the 2-worker fit and the ensemble against the 60 s target for the whole converged fit.
4. One merit evaluation under the physical rules (200 random starts, value, gradient, Gauss-Newton
   Hessian): the compiled path (``_Merit(method="kernel")``: the data terms, the static deflections
   and the derivatives of the damping rules in numba) against the numpy path (``method="numpy"``).
5. The LM loop: one whole search (J1 under the physical rules: multistart, basin hopping, polish; one
   process) with ``lm_batched``'s compiled driver (each row's loop in one compiled call) against its
   batched loop in Python around the same compiled merit; the two must end identical.

Timing protocol: benchmarks/timing.py (set-up outside the timed region, a warm-up, the same
number of runs per side, median with min-max, load noted). The whole fits are warmed up with a
smoke-size call (the full size once more would double a minutes-long run). BLAS threads are
pinned to one (``OPENBLAS_NUM_THREADS=1`` before numpy is imported): the batched small solves
are slower, not faster, with more BLAS threads on a shared machine.

Run: python benchmarks/bench_fit.py [--smoke] [--runs N]   (writes benchmarks/results/bench_fit.md)
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import yaml  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import bench_args, compare, headline, load_note, measure, ratio_text, write_result  # noqa: E402

from seatvib.fit import (Bounds, ConvergedSettings, EnsembleSettings, GASettings, ParamMap,  # noqa: E402
                         PhysicalConstraints, ensemble, fit_converged, fit_paper, lm_batched, objectives,
                         read_measured)
from seatvib.fit import _LocalRuns, _Merit, _Residuals, _search  # noqa: E402
from seatvib.models import load_model  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def scipy_multistart(pm, res, u0, max_nfev):
    from scipy.optimize import least_squares

    def fun(u):
        th, _ = pm(u[None])
        return res(th, keys=["apm"])["apm"][0][0]

    def jac(u):
        th, Jt = pm(u[None])
        return (res(th, keys=["apm"])["apm"][1] @ Jt)[0]

    out = []
    for u in u0:
        s = least_squares(fun, u, jac=jac, method="trf", max_nfev=max_nfev, xtol=1e-12, ftol=1e-12, gtol=1e-12)
        out.append(2 * s.cost)
    return np.array(out)


def cma_run(pm, model, data, x0, seed, max_evals):
    import cma

    es = cma.CMAEvolutionStrategy(x0, 0.8, {"seed": seed + 1, "popsize": 40, "maxfevals": max_evals,
                                            "verbose": -9, "tolfun": 1e-12, "tolx": 1e-10})
    while not es.stop():
        X = es.ask()
        th, _ = pm(np.asarray(X))
        es.tell(X, np.log(objectives(model, th, data)[:, 2]).tolist())
    return float(np.exp(es.result.fbest))


def main():
    args = bench_args(__doc__, runs=1)
    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())["fit"]
    model = load_model(ROOT / "resources/models/paper_6dof.yaml")
    data = read_measured(ROOT / "resources/boileau/table1.csv")
    total = float(cfg["total_mass_kg"])
    bounds = Bounds.from_config(model, cfg["bounds"])
    ga = GASettings.from_config(cfg["ga"])
    cs = ConvergedSettings.from_config(cfg["converged"])
    es = EnsembleSettings.from_config(cfg["ensemble"])
    n_local = 200
    if args.smoke:
        ga = GASettings(pop_size=12, n_gen=4, seed=ga.seed, polish=False)
        cs = ConvergedSettings(n_starts=8, max_iter=20, hop_chains=2, hop_children=2, hop_rounds=1,
                               polish_top=2, polish_iter=20, n_eq15_seeds=2)
        es = EnsembleSettings(n_walkers=40, n_burn=5, n_steps=10, thin=1, n_prior=20, map_iter=10)
        n_local = 4
    tiny_ga = GASettings(pop_size=8, n_gen=2, seed=1, polish=False)
    tiny_cs = ConvergedSettings(n_starts=4, max_iter=5, hop_chains=2, hop_children=1, hop_rounds=1,
                                polish_top=1, polish_iter=5, n_eq15_seeds=1)

    # 1. whole fits (warm-up: a tiny call each)
    fit_paper(model, data, bounds, total, tiny_ga)
    fit_converged(model, data, bounds, total, tiny_cs)
    t = compare({"ga": lambda: fit_paper(model, data, bounds, total, ga),
                 "cv": lambda: fit_converged(model, data, bounds, total, cs)}, runs=args.runs, warmup=0)
    t_ga, t_cv = t["ga"], t["cv"]
    r_ga, r_cv = t_ga.result, t_cv.result

    # 2. one objective, same starts
    pm = ParamMap(model, bounds, total)
    res = _Residuals(model, data, "abs")
    mer = _Merit(pm, res, "J3")
    u0 = pm.random(np.random.default_rng(1), n_local)
    it = 20 if args.smoke else 300
    n_eval = int(lm_batched(mer, u0, max_iter=it).n_iter.sum())  # the LM's evaluations: CMA-ES gets as many
    n_cma = 3 if not args.smoke else 1
    t = compare({"lm": lambda: lm_batched(mer, u0, max_iter=it), "scipy": lambda: scipy_multistart(pm, res, u0, it),
                 "cma": lambda: np.array([cma_run(pm, model, data, u0[i], i, n_eval // n_cma) for i in range(n_cma)])},
                runs=args.runs, warmup=args.warmup)
    t_lm, t_sp, t_cma = t["lm"], t["scipy"], t["cma"]
    J_lm = np.exp(t_lm.result.merit)
    assert int(t_lm.result.n_iter.sum()) == n_eval
    J_sp = t_sp.result
    J_cma = t_cma.result

    # 3. the physical fit (the default refit, config fit.physical) and the ensemble around it
    pc = PhysicalConstraints.from_config(cfg["physical"], total)
    fit_converged(model, data, bounds, total, tiny_cs, pc)
    cs_ph = tiny_cs if args.smoke else cs
    t = compare({"w2": lambda: fit_converged(model, data, bounds, total, cs_ph, pc, workers=2),
                 "w1": lambda: fit_converged(model, data, bounds, total, cs_ph, pc, workers=1)},
                runs=args.runs, warmup=0)
    t_ph, t_ph1 = t["w2"], t["w1"]
    phys = t_ph.result
    same = bool(np.array_equal(phys.theta, t_ph1.result.theta))
    t_en = measure(lambda: ensemble(model, data, bounds, total, phys.theta, es, pc), runs=args.runs, warmup=0)
    en = t_en.result
    whole = t_ph.median + t_en.median

    # 4. one merit evaluation under the physical rules, compiled against numpy
    pm_ph = ParamMap(model, pc.apply_to_bounds(model, bounds), total)
    u_ph = pm_ph.random(np.random.default_rng(2), 200)
    mk = _Merit(pm_ph, res, "J3", constraints=pc, method="kernel")
    mn = _Merit(pm_ph, res, "J3", constraints=pc, method="numpy")
    t = compare({"k": lambda: mk(u_ph), "n": lambda: mn(u_ph)}, runs=max(args.runs, 5 if args.smoke else 20),
                warmup=args.warmup)
    t_mk, t_mn = t["k"], t["n"]
    # 5. the LM loop: compiled driver against the batched loop, one whole search
    mj = _Merit(pm_ph, res, "J1", constraints=pc)
    cs_s = tiny_cs if args.smoke else cs
    t = compare({lab: (lambda cl=cl: _search(mj, np.random.default_rng(11), cs_s,
                                             runs=_LocalRuns(cs_s.lm_chunks, compiled_loop=cl)))
                 for lab, cl in (("compiled", True), ("batched", False))},
                runs=max(args.runs, 1 if args.smoke else 3), warmup=1)
    t_lc, t_lb = t["compiled"], t["batched"]
    sc, sb = t_lc.result, t_lb.result
    loops_same = bool(np.array_equal(sc.u, sb.u) and np.array_equal(sc.merit, sb.merit)
                      and sc.n_lm_iterations == sb.n_lm_iterations)
    target_s = 60.0   # issue 9 item 5: the whole converged fit
    verdict = "met" if whole <= target_s else "not met"

    def js(J):
        return " / ".join(f"{v:.4g}" for v in J)

    lines = [
        "# Benchmark: converged fit vs the paper's GA" + (" (smoke)" if args.smoke else ""),
        "",
        f"Machine: {load_note(args.load_start)}. The sides of each comparison are timed interleaved "
        "(benchmarks/timing.py).",
        "",
        "## The whole fit (J1*, J2*, J3*, then Eq 15), paper bounds (`fit.bounds`)",
        "",
        "| method | J1* / J2* / J3* | J1 / J2 / J3 of the refit | Eq 15 | time |",
        "|---|---|---|---|---|",
        f"| `fit_paper` (GA {ga.pop_size}×{ga.n_gen}, 4 runs, SLSQP polish {'on' if ga.polish else 'off'}) | "
        f"{js(r_ga.J_star)} | {js(r_ga.J)} | {r_ga.criterion:.4g} | {t_ga.text()} |",
        f"| `fit_converged` ({cs.n_starts} starts + basin hopping per objective) | {js(r_cv.J_star)} | {js(r_cv.J)} | "
        f"{r_cv.criterion:.4g} | {t_cv.text()} |",
        "",
        f"Time ratio GA / converged: {ratio_text(t_ga, t_cv)}. Starts within 1 % of the best (converged fit): "
        + ", ".join(f"{k} {d['n_within_1pct']}/{d['n_starts']}" for k, d in r_cv.diagnostics.items()) + ".",
        "(Eq 15 values are not comparable between rows: each is relative to its own ideal point.)",
        "",
        f"## One objective (J3), the same {n_local} random starts",
        "",
        "| solver | best J3 | median J3 | time |",
        "|---|---|---|---|",
        f"| `lm_batched` ({it} iterations, all starts together) | {J_lm.min():.4g} | {np.median(J_lm):.4g} | {t_lm.text()} |",
        f"| `scipy.optimize.least_squares` trf, same Jacobian, ≤ {it} evaluations per start | {J_sp.min():.4g} | "
        f"{np.median(J_sp):.4g} | {t_sp.text()} |",
        f"| CMA-ES, {n_cma} runs sharing the LM's {n_eval} evaluations | {J_cma.min():.4g} | {np.median(J_cma):.4g} | "
        f"{t_cma.text()} |",
        "",
        f"Time ratio scipy / lm_batched: {ratio_text(t_sp, t_lm)}.",
        "",
        "## The physical fit (the default refit that drives the rides, `fit.physical`) and its ensemble",
        "",
        "| step | J1* / J2* / J3* | J1 / J2 / J3 of the refit | Eq 15 | time |",
        "|---|---|---|---|---|",
        f"| `fit_converged` with the physical rules, 2 worker processes | {js(phys.J_star)} | {js(phys.J)} | "
        f"{phys.criterion:.4g} | {t_ph.text()} |",
        f"| the same, 1 process | {js(t_ph1.result.J_star)} | {js(t_ph1.result.J)} | {t_ph1.result.criterion:.4g} | "
        f"{t_ph1.text()} |",
        "",
        f"Time ratio 1 process / 2 workers: {ratio_text(t_ph1, t_ph)}; the two refits are "
        f"{'bit-identical' if same else 'NOT identical'} (the batches of local runs are split into "
        f"`fit.converged.lm_chunks` = {cs_ph.lm_chunks} fixed chunks, whatever the number of workers). "
        f"Local LM iterations: " + ", ".join(f"{k} {d['n_lm_iterations']}" for k, d in phys.diagnostics.items()) + ".",
        "",
        "Starts within 1 % of the best: " + ", ".join(f"{k} {d['n_within_1pct']}/{d['n_starts']} "
                                                         f"({d['n_rounds']} rounds)" for k, d in phys.diagnostics.items()) + ".",
        f"The whole converged fit of the default body on the 2 cores (ideal point, Eq 15 with 2 workers, then the "
        f"ensemble; medians): {whole:.1f} s "
        f"(target of issue 9 item 5: {target_s:.0f} s; {verdict}).",
        "",
        f"emcee, {es.n_walkers} walkers × ({es.n_burn} + {es.n_steps}) steps: {t_en.text()}; acceptance "
        f"{en.diagnostics['acceptance_fraction']:.2f}, autocorrelation time ≤ {en.diagnostics['autocorr_time_max_steps']:.3g} "
        f"steps, {en.diagnostics['n_effective']:.3g} effective draws.",
        "",
        headline("the whole fit (J1*, J2*, J3*, then Eq 15) on Boileau's Table 1, paper bounds",
                 f"{t_cv.text()}, `fit_converged`, J3* {r_cv.J_star[2]:.4g}",
                 f"the paper's GA `fit_paper` ({ga.pop_size}×{ga.n_gen}): {t_ga.text()}, J3* {r_ga.J_star[2]:.4g}",
                 (t_ga, t_cv)),
        "",
        headline("the whole converged fit of the default body (physical rules: ideal point, Eq 15; then the ensemble)",
                 f"{whole:.1f} s (fit {t_ph.text()}, ensemble {t_en.text()}), J3* {phys.J_star[2]:.4g}; "
                 f"target {target_s:.0f} s: {verdict}",
                 f"the paper's GA `fit_paper` ({ga.pop_size}×{ga.n_gen}, paper bounds, no physical rules): {t_ga.text()}",
                 f"{whole / t_ga.median:.3g}× the GA's time (the GA timed in the same run)"),
        "",
        f"## One merit evaluation under the physical rules ({len(u_ph)} random starts: J3, gradient, Gauss-Newton "
        "Hessian, penalties)",
        "",
        f"Compiled (`method=\"kernel\"`): {t_mk.text()}; numpy (`method=\"numpy\"`): {t_mn.text()}; "
        f"ratio {ratio_text(t_mn, t_mk)}.",
        "",
        headline("one merit evaluation under the physical rules (200 starts: value, gradient, GN Hessian, penalties)",
                 f"{t_mk.text()}, compiled data terms, static deflections and damping-rule derivatives",
                 f"the numpy path (`method=\"numpy\"`): {t_mn.text()}", (t_mn, t_mk)),
        "",
        "## The LM loop: one whole search (J1, physical rules, one process)",
        "",
        f"`lm_batched`'s compiled driver: {t_lc.text()}; its batched loop in Python (the same compiled merit): "
        f"{t_lb.text()}; ratio {ratio_text(t_lb, t_lc)}. {sc.n_lm_iterations} local LM iterations, "
        f"{sc.n_rounds} rounds; the two searches end {'identical' if loops_same else 'NOT identical'} "
        f"(end points, merits, iteration counts).",
        "",
        headline("one whole search (J1 under the physical rules: multistart, basin hopping, polish), one process",
                 f"{t_lc.text()}, `lm_batched`'s compiled driver, {sc.n_lm_iterations} LM iterations",
                 f"its batched loop in Python around the same compiled merit: {t_lb.text()}"
                 + ("" if loops_same else " (NOT identical)"), (t_lb, t_lc)),
        "",
        headline(f"one objective (J3) from {n_local} random starts, ≤ {it} iterations each",
                 f"{t_lm.text()}, `lm_batched`, best J3 {J_lm.min():.4g}",
                 f"`scipy.optimize.least_squares` one start at a time: {t_sp.text()}, best J3 {J_sp.min():.4g}",
                 (t_sp, t_lm)),
    ]
    write_result("bench_fit", "\n".join(lines) + "\n", args)


if __name__ == "__main__":
    main()
