# Biodynamics (paper sections 3 and 5): Boileau data -> audit -> fits -> Table 2, fit errors, Figs 6-8,
# convergence, modes, physical checks, ensemble and identifiability, Pareto front.
#
# Fits: the converged fit (seatvib.fit.fit_converged) for two bound sets x the seeds,
#   paper    = fit.bounds (the paper's problem as stated),
#   physical = fit.bounds plus the rules of fit.physical;
# seeds = fit.converged.seed (the main seed) + fit.seed_spread.seeds. One job per (bound set, seed):
# a seed added to the list adds two jobs and reruns only the convergence table; each job's result
# is its own file with its own provenance; -c2 and a cluster balance twelve jobs better than two.
# The body every ride drives (BODY_INPUTS: results/fit/refit_parameters.csv) is the physical fit at
# the main seed, copied by rule refit, so changing the other seeds reruns no ride.
# The paper's GA (fit_paper, its documented method) stays for comparison: rule fit_ga, and
# fit_ga_seed / seed_spread for its spread over the same seeds.
from seatvib.report.figures.table import BIODYNAMIC_KINDS, figure_path, figures_of

BIO_FIGURES = figures_of(BIODYNAMIC_KINDS)  # fig06-fig08: the literal figure table

FIT_CONVERGED = config["fit"].get("converged") or {}
FIT_PHYSICAL = config["fit"].get("physical") or {}
FIT_ENSEMBLE = config["fit"].get("ensemble") or {}
MAIN_SEED = int(FIT_CONVERGED.get("seed", 1))
FIT_SEEDS = list(dict.fromkeys([MAIN_SEED, *map(int, config["fit"]["seed_spread"]["seeds"])]))
BOUND_SETS = ("paper", "physical")
GA_MAIN_SEED = int(config["fit"]["ga"]["seed"])
# the GA fits of the seed spread: the main GA fit unless its seed is listed, then the listed seeds
GA_SPREAD = ([] if GA_MAIN_SEED in config["fit"]["seed_spread"]["seeds"] else [("results/fit/ga_parameters.csv", GA_MAIN_SEED)]) + [
    (f"results/fit/seeds/seed_{s}.csv", int(s)) for s in config["fit"]["seed_spread"]["seeds"]
]


REFIT_PAPER = converged("paper", MAIN_SEED, "csv")
SUMMARY_PAPER = converged("paper", MAIN_SEED, "json")
ENSEMBLE_DRAWS = "results/fit/ensemble_draws.csv"

FINAL_TARGETS.extend(
    [
        "results/tables/data_audit.csv",
        "results/tables/table2_parameters.csv",
        "results/tables/fit_errors.csv",
        "results/tables/fit_convergence.csv",
        "results/tables/fit_seed_spread.csv",
        "results/tables/modes.csv",
        "results/tables/physical_checks.csv",
        "results/tables/identifiability.csv",
        "results/tables/identifiable_combinations.csv",
        "results/tables/pareto_front.csv",
        *[figure_path(f) for f in BIO_FIGURES.values()],
        "results/figures/ga_convergence.png",
        "results/figures/pareto_front.png",
    ]
)


rule audit_data:
    input:
        data=config["data"]["boileau"],
    output:
        table=report("results/tables/data_audit.csv", caption="../report/data_audit.rst", category="3. Biodynamic model"),
    params:
        **config["audit"],
    log:
        f"{LOGS}/audit_data.log",
    script:
        STEP


rule fit_ga:
    input:
        data=config["data"]["boileau"],
        model=FIT_MODEL,
    output:
        refit="results/fit/ga_parameters.csv",
        summary="results/fit/ga_summary.json",
        history="results/fit/ga_history.csv",
    params:
        ga=config["fit"]["ga"],
        **fit_params(),
    priority: PRIORITY["medium"]
    log:
        f"{LOGS}/fit_ga.log",
    benchmark:
        f"{BENCH}/fit_ga.tsv"
    resources:
        runtime=30,
        mem_mb=2000,
    script:
        STEP


rule fit_ga_seed:
    input:
        data=config["data"]["boileau"],
        model=FIT_MODEL,
    output:
        refit="results/fit/seeds/seed_{seed}.csv",
        summary="results/fit/seeds/seed_{seed}.json",
        history="results/fit/seeds/seed_{seed}_history.csv",
    params:
        ga=lambda wc: {**config["fit"]["ga"], "seed": int(wc.seed)},
        **fit_params(),
    wildcard_constraints:
        seed=r"\d+",
    priority: PRIORITY["medium"]
    log:
        f"{LOGS}/fit_ga_seed_{{seed}}.log",
    benchmark:
        f"{BENCH}/fit_ga_seed_{{seed}}.tsv"
    resources:
        runtime=30,
        mem_mb=2000,
    script:
        STEP


rule seed_spread:
    input:
        fits=[p for p, _ in GA_SPREAD],
        model=FIT_MODEL,
        data=config["data"]["boileau"],
    output:
        table=report("results/tables/fit_seed_spread.csv", caption="../report/fit_seed_spread.rst", category="3. Biodynamic model"),
    params:
        seeds=[s for _, s in GA_SPREAD],
    log:
        f"{LOGS}/seed_spread.log",
    script:
        STEP


rule fit_converged:
    input:
        data=config["data"]["boileau"],
        model=FIT_MODEL,
    output:
        refit=converged("{bounds}", "{seed}", "csv"),
        summary=converged("{bounds}", "{seed}", "json"),
    params:
        converged=lambda wc: {**FIT_CONVERGED, "seed": int(wc.seed)},
        # the paper's bounds alone: no physical rules (and changing them reruns only the physical fits)
        physical=lambda wc: FIT_PHYSICAL if wc.bounds == "physical" else None,
        bound_set=lambda wc: wc.bounds,
        **fit_params(),
    wildcard_constraints:
        bounds="|".join(BOUND_SETS),
        seed=r"\d+",
    threads: 1  # one BLAS thread (workflow/scripts/step.py sets OPENBLAS_NUM_THREADS=1)
    priority: fit_priority
    log:
        f"{LOGS}/fit_converged_{{bounds}}_seed{{seed}}.log",
    benchmark:
        f"{BENCH}/fit_converged_{{bounds}}_seed{{seed}}.tsv"
    resources:
        runtime=30,
        mem_mb=2000,
    script:
        STEP


rule refit:
    input:
        model=FIT_MODEL,
        refit=converged("physical", MAIN_SEED, "csv"),
        summary=converged("physical", MAIN_SEED, "json"),
    output:
        refit=BODY_INPUTS["refit"],
        summary="results/fit/fit_summary.json",
    log:
        f"{LOGS}/refit.log",
    script:
        STEP


rule fit_convergence:
    input:
        summaries=[converged(b, s, "json") for b in BOUND_SETS for s in FIT_SEEDS],
    output:
        table=report("results/tables/fit_convergence.csv", caption="../report/fit_convergence.rst", category="3. Biodynamic model"),
    params:
        main_seed=MAIN_SEED,
    log:
        f"{LOGS}/fit_convergence.log",
    script:
        STEP


rule ensemble:
    input:
        data=config["data"]["boileau"],
        model=FIT_MODEL,
        refit=BODY_INPUTS["refit"],
    output:
        draws=ENSEMBLE_DRAWS,
        prior="results/fit/ensemble_prior_draws.csv",
        summary="results/fit/ensemble_summary.json",
    params:
        ensemble=FIT_ENSEMBLE,
        physical=FIT_PHYSICAL,
        **fit_params(),
    threads: 1
    log:
        f"{LOGS}/ensemble.log",
    benchmark:
        f"{BENCH}/ensemble.tsv"
    resources:
        runtime=30,
        mem_mb=2000,
    script:
        STEP


rule identifiability:
    input:
        data=config["data"]["boileau"],
        model=FIT_MODEL,
        refit=BODY_INPUTS["refit"],
        draws=ENSEMBLE_DRAWS,
        prior="results/fit/ensemble_prior_draws.csv",
    output:
        table=report("results/tables/identifiability.csv", caption="../report/identifiability.rst", category="3. Biodynamic model"),
        combinations=report("results/tables/identifiable_combinations.csv", caption="../report/identifiable_combinations.rst", category="3. Biodynamic model"),
    params:
        physical=FIT_PHYSICAL,
        **fit_params(),
    log:
        f"{LOGS}/identifiability.log",
    script:
        STEP


rule body_tables:
    input:
        model=FIT_MODEL,
        wan=config["models"]["wan"],
        refit=BODY_INPUTS["refit"],
        refit_paper=REFIT_PAPER,
        ga="results/fit/ga_parameters.csv",
    output:
        modes=report("results/tables/modes.csv", caption="../report/modes.rst", category="3. Biodynamic model"),
        checks=report("results/tables/physical_checks.csv", caption="../report/physical_checks.rst", category="3. Biodynamic model"),
    params:
        physical=FIT_PHYSICAL,
        total_mass_kg=config["fit"]["total_mass_kg"],
    log:
        f"{LOGS}/body_tables.log",
    script:
        STEP


rule pareto:
    input:
        data=config["data"]["boileau"],
        model=FIT_MODEL,
        wan=config["models"]["wan"],
        refit=BODY_INPUTS["refit"],
        refit_paper=REFIT_PAPER,
        summary_paper=SUMMARY_PAPER,
        ga="results/fit/ga_parameters.csv",
        ga_summary="results/fit/ga_summary.json",
    output:
        table=report("results/tables/pareto_front.csv", caption="../report/pareto_table.rst", category="3. Biodynamic model"),
        figure=report("results/figures/pareto_front.png", caption="../report/pareto_figure.rst", category="3. Biodynamic model"),
    params:
        pareto=config["fit"]["pareto"],
        **fit_params(),
    log:
        f"{LOGS}/pareto.log",
    benchmark:
        f"{BENCH}/pareto.tsv"
    resources:
        runtime=30,
        mem_mb=2000,
    script:
        STEP


rule fit_tables:
    input:
        data=config["data"]["boileau"],
        model=FIT_MODEL,
        wan=config["models"]["wan"],
        refit=BODY_INPUTS["refit"],
        refit_paper=REFIT_PAPER,
        summary_paper=SUMMARY_PAPER,
        ga="results/fit/ga_parameters.csv",
        draws=ENSEMBLE_DRAWS,
    output:
        table2=report("results/tables/table2_parameters.csv", caption="../report/table2.rst", category="3. Biodynamic model"),
        errors=report("results/tables/fit_errors.csv", caption="../report/fit_errors.rst", category="3. Biodynamic model"),
    log:
        f"{LOGS}/fit_tables.log",
    script:
        STEP


rule biodynamic_figures:
    input:
        data=config["data"]["boileau"],
        model=FIT_MODEL,
        wan=config["models"]["wan"],
        refit=BODY_INPUTS["refit"],
        refit_paper=REFIT_PAPER,
        draws=ENSEMBLE_DRAWS,
        history="results/fit/ga_history.csv",
    output:
        **{
            k: report(figure_path(f), caption=f"../report/{k}.rst", category="3. Biodynamic model")
            for k, f in BIO_FIGURES.items()
        },
        convergence=report("results/figures/ga_convergence.png", caption="../report/ga_convergence.rst", category="3. Biodynamic model"),
    params:
        **config["plots"],
    log:
        f"{LOGS}/biodynamic_figures.log",
    script:
        STEP
