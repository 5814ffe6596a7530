"""Benchmark: one `discover` with a base prior, its Jacobian, and the Laplace evidence against nested sampling.

Cases: synthetic Table-1-grid data sets (17 frequencies, STHT + DPMI + APM, 2 % noise) from the
paper's 6-DoF with perturbed parameters plus a hidden effect, the base given with a 3 % (or 10 %)
calibration error and the matching prior (``--base-sd``), and without a base (population prior).

1. one ``discover`` per mode (prior 3 %, prior 10 %, population prior, reference pair), as shipped
   (analytic FRF Jacobian in the batched Levenberg-Marquardt), against the obvious alternative in
   the same run: the same procedure with forward-difference Jacobians through the batched FRF;
2. the Laplace evidence of the base and of a candidate against nested sampling (ultranest,
   vectorised likelihood, population slice sampler) on a few cases: ln Z and ln B agreement;
3. the hidden-effect batch: the per-job times of the workflow's Snakemake benchmarks
   (``results/benchmarks/discovery_batch_*.tsv``, not committed) when present.

Run: python benchmarks/bench_discovery.py [--smoke] [--runs N]
(writes benchmarks/results/bench_discovery.md; ``--smoke``: one tiny case per part, scratch output).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import ROOT, bench_args, bench_parser, compare, headline, load_note, ratio_text, write_result  # noqa: E402

import seatvib.discovery as disc  # noqa: E402
from seatvib.discovery import BasePrior, Settings, discover, nested_sampling_evidence, population_prior, reference_prior  # noqa: E402
from seatvib.models import load_model  # noqa: E402
from seatvib.studies.discovery_batch import grid_frequencies, make_set  # noqa: E402


NLIVE, MAX_NCALLS = 100, 1_000_000  # nested sampling in 19-23 dimensions: minutes per model on 2 busy cores


def _fd_jac(self, X, R0):
    """The alternative: forward differences of the residuals through the batched FRF (d + 1 evaluations)."""
    S, d = X.shape
    h = 1e-6 * np.maximum(1.0, np.abs(X))
    Xp = (X[:, None, :] + h[:, None, :] * np.eye(d)[None]).reshape(S * d, d)
    Rp = self.residuals(Xp).reshape(S, d, -1)
    return ((Rp - R0[:, None, :]) / h[:, :, None]).transpose(0, 2, 1)


def main() -> str:
    ap = bench_parser(__doc__, runs=3)
    ap.add_argument("--workflow-benchmarks", type=Path, default=ROOT / "results" / "benchmarks",
                    help="the Snakemake benchmark files of a finished build (default results/benchmarks; "
                         "e.g. those of a clean rebuild in a scratch copy)")
    args = bench_args(parser=ap)
    model = load_model(ROOT / "resources" / "models" / "paper_6dof.yaml")
    f = grid_frequencies({"from_csv": ROOT / "resources" / "boileau" / "table1.csv"})
    st = Settings()
    cases = [("prior 3 %", "backrest_support", 3.0, 0.03), ("prior 10 %", "visceral_mode", 6.0, 0.10),
             ("population prior", "seat_cushion", 6.0, None), ("reference pair", "backrest_support", 3.0, "ref")]
    if args.smoke:
        cases = cases[:1]
    lines = ["# bench_discovery", "", f"Machine: {load_note(args.load_start)}.",
             "Data: Table 1's 17 frequencies, STHT + DPMI + APM (51 points), 2 % noise, a hidden effect. "
             f"Median (min–max) of {args.runs} interleaved timed runs per side after {args.warmup} warm-up, imports and data "
             "generation outside the timed region. Numbers measured on a shared, busy machine: re-measure on a quiet one.", "",
             "## One `discover` with a base prior", "",
             "| case | verdict | analytic Jacobian (shipped) | forward differences (alternative) | FD / analytic |",
             "|---|---|---|---|---|"]
    analytic = disc._Fit.jac
    heads = []
    for label, eff, strength, cal in cases:
        s = make_set(model, eff, strength, f, 7, grid="table1", calibration_error_rel=cal if isinstance(cal, float) else 0.0,
                     reference=(cal == "ref"))
        if isinstance(cal, float):
            run = lambda s=s, cal=cal: discover(s.data, model, BasePrior.from_sd(model, s.calibrated_theta, cal), None, st, 7)  # noqa: E731
        elif cal is None:
            run = lambda s=s: discover(s.data, model, None, 60.98, st, 7)  # noqa: E731
        else:
            def run(s=s):
                post, _ = reference_prior(s.reference_data, model, population_prior(model), st, 7)
                return discover(s.data, model, post, None, st, 7, mode="reference")
        def with_jac(jac, run=run):
            def call():
                disc._Fit.jac = jac
                try:
                    return run()
                finally:
                    disc._Fit.jac = analytic
            return call

        t = compare({"analytic": with_jac(analytic), "fd": with_jac(_fd_jac)}, runs=args.runs, warmup=args.warmup)
        ta, tf = t["analytic"], t["fd"]
        d = ta.result
        lines.append(f"| {label}, hidden {eff} ({strength:g}× noise) | {'+'.join(d.effects) or d.status} | {ta.text('s')} | "
                     f"{tf.text('s')} | {ratio_text(tf, ta)} |")
        print(lines[-1], flush=True)
        if not heads:  # the headline: the first case (a base with a 3 % prior, issue 11's target case)
            heads.append(headline(f"one `discover` ({label}; Table 1 grid, 51 points; hidden {eff})",
                                  f"{ta.text('s')}, analytic FRF Jacobian (shipped)",
                                  f"forward-difference Jacobians through the batched FRF: {tf.text('s')}", (tf, ta)))
    lines += ["", *heads, "", "Target (issue 11): one `discover` with a prior ≤ 10 s on 2 cores.", "",
              "## Laplace evidence against nested sampling", "",
              "ultranest (vectorised likelihood on the batched FRF; population slice sampler, 2·d steps, "
              f"{NLIVE} live points, at most {MAX_NCALLS} likelihood calls; the same priors and σ-marginalised likelihood). "
              "ln Z in nats.", "",
              "| case | model | dim | ln Z Laplace | ln Z nested sampling (± err) | difference | likelihood calls |",
              "|---|---|---|---|---|---|---|"]
    ns_cases = [("prior 3 %, hidden backrest 3×", "backrest_support", 3.0, 0.03, ("none", "backrest_support")),
                ("prior 3 %, null", "none", 0.0, 0.03, ("none", "backrest_support"))]
    if args.smoke:
        ns_cases = [("prior 3 %, null (smoke: few calls)", "none", 0.0, 0.03, ("none",))]
    lnb_rows = []
    for label, eff, strength, cal, models in ns_cases:
        s = make_set(model, eff, strength, f, 5, grid="table1", calibration_error_rel=cal)
        pr = BasePrior.from_sd(model, s.calibrated_theta, cal)
        res = {}
        for m in models:
            r = nested_sampling_evidence(s.data, model, m, pr, seed=1, min_num_live_points=50 if args.smoke else NLIVE,
                                         max_ncalls=20000 if args.smoke else MAX_NCALLS)
            print(label, m, r, flush=True)
            res[m] = r
            lines.append(f"| {label} | {m} | {r['dim']} | {r['laplace_logz']:.2f} | {r['logz']:.2f} ± {r['logz_err']:.2f} | "
                         f"{r['laplace_logz'] - r['logz']:+.2f} | {r['ncall']} |")
        if len(models) == 2:
            a, b = (res[m] for m in models)
            lnb_rows.append(f"| {label} | {models[1]} | {b['laplace_logz'] - a['laplace_logz']:.2f} | "
                            f"{b['logz'] - a['logz']:.2f} |")
    if lnb_rows:
        lines += ["", "| case | candidate | ln B Laplace | ln B nested sampling |", "|---|---|---|---|", *lnb_rows]
    lines += ["", "## Hidden-effect batch (`results/discovery/confusion.csv`)", ""]
    bench = sorted(args.workflow_benchmarks.glob("discovery_*.tsv"))
    if bench and not args.smoke:
        jobs = []
        for p in bench:
            t = pd.read_csv(p, sep="\t").iloc[-1]
            jobs.append((p.stem.replace("discovery_", ""), float(t["s"]), float(t["cpu_time"])))
        batch = [j for j in jobs if j[0].startswith("batch_")]
        lines += ["Per-job time from the workflow's Snakemake benchmarks of a finished build (`batch_<mode>`: the "
                  "hidden-effect batch, one job per mode; `run_<case>`: the example discoveries of the report). "
                  "Wall time is inflated when the machine is shared (other jobs of the build run beside it); "
                  "CPU time is the job's own work.", "",
                  "| job | wall (s) | CPU (s) |", "|---|---|---|"] + [f"| {j} | {w:.1f} | {c:.1f} |" for j, w, c in jobs]
        wb, cb = sum(j[1] for j in batch), sum(j[2] for j in batch)
        wa, ca = sum(j[1] for j in jobs), sum(j[2] for j in jobs)
        lines += ["", f"The batch ({len(batch)} jobs): {wb:.0f} s of job wall time, {cb:.0f} s of CPU time; with the "
                  f"{len(jobs) - len(batch)} example runs: {wa:.0f} s wall, {ca:.0f} s CPU (target: the whole batch "
                  f"≤ 180 s of the rebuild)."]
    else:
        lines += ["No workflow benchmarks found (run the discovery rules first), or smoke run."]
    text = "\n".join(lines) + "\n"
    write_result("bench_discovery", text, args)
    return text


if __name__ == "__main__":
    main()
