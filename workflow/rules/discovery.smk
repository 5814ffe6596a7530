# Discrepancy discovery (beyond the paper, issue 4): `seatvib discover` on every data set of
# config `discovery.datasets` (Boileau's data and synthetic hidden-effect examples), and the
# hidden-effect batch behind the confusion matrix (results/discovery/confusion.csv).
#
# Synthetic example sets are generated into results/discovery/data/<name>/ (data.csv, the true
# base as base_parameters.csv, truth.json, the same subject without the effect as reference.csv).
# Batch modes: calibrated (the true base, exact), miscalibrated (a base with a stated calibration
# error and the matching prior), joint (population prior), reference (base fitted to a reference
# condition first), variant (effects in a second form). One job per mode (a job's start-up costs
# more than many cases); each job regenerates its cases from their seeds. Helpers (pure functions
# of the config) live in seatvib.workflow.parse; the config's cross-checks run with the rest of the
# validation (seatvib.workflow.config).
from seatvib.workflow.parse import batch_config, dataset_inputs, dataset_seed

DISC = config["discovery"]
DISC_SETS = DISC["datasets"]
DISC_BATCH = DISC["batch"]
DISC_CANDIDATES = DISC["settings"].get(
    "candidates", ["backrest_support", "visceral_mode", "hysteretic_damping", "seat_cushion",
                   "frequency_dependent_damping"])
DISC_MODES = [m for m in ("calibrated", "miscalibrated", "joint", "reference", "variant") if m in DISC_BATCH]
DISC_MODEL = config["models"][DISC["model"]]
DISC_SYNTH = [n for n, d in DISC_SETS.items() if "synthetic" in d]
DISC_GRID_FILES = sorted({s["from_csv"] for s in DISC_BATCH["grids"].values() if "from_csv" in s})


FINAL_TARGETS.extend(
    expand("results/discovery/{name}/{f}", name=list(DISC_SETS), f=["verdict.json", "report.md", "discovery.png"])
)
FINAL_TARGETS.extend(
    [
        "results/discovery/confusion.csv",
        "results/discovery/confusion.png",
        "results/discovery/accuracy_by_strength.csv",
        "results/discovery/batch_cases.csv",
    ]
)
REPLICATION_INPUTS.update(
    {
        "discovery_confusion": "results/discovery/confusion.csv",
        "discovery_by_strength": "results/discovery/accuracy_by_strength.csv",
    }
)
if "boileau" in DISC_SETS:
    REPLICATION_INPUTS.update({"discovery_boileau": "results/discovery/boileau/verdict.json"})


rule discovery_synthetic_set:
    input:
        model=DISC_MODEL,
        grids=DISC_GRID_FILES,
    output:
        data="results/discovery/data/{name}/data.csv",
        base="results/discovery/data/{name}/base_parameters.csv",
        truth="results/discovery/data/{name}/truth.json",
        reference="results/discovery/data/{name}/reference.csv",
    wildcard_constraints:
        name=one_of(DISC_SYNTH),
    params:
        name=lambda wc: wc.name,
        synthetic=lambda wc: DISC_SETS[wc.name]["synthetic"],
        batch=batch_config(DISC_BATCH, None),
    log:
        f"{LOGS}/discovery_synthetic_set_{{name}}.log",
    script:
        STEP


rule discovery_run:
    input:
        unpack(lambda wc: dataset_inputs(DISC_SETS, wc.name, DISC_MODEL)),
    output:
        verdict="results/discovery/{name}/verdict.json",
        report="results/discovery/{name}/report.md",
        figure=report("results/discovery/{name}/discovery.png", caption="../report/discovery_run.rst", category="7. Discrepancy discovery (beyond the paper)"),
    wildcard_constraints:
        name=one_of(DISC_SETS),
    params:
        settings=DISC["settings"],
        overrides=lambda wc: DISC_SETS[wc.name].get("overrides", {}),
        base_sd=lambda wc: DISC_SETS[wc.name].get("base_sd"),
        seed=lambda wc: dataset_seed(DISC_SETS[wc.name]),
        total_mass_kg=lambda wc: DISC_SETS[wc.name].get("total_mass_kg"),
    log:
        f"{LOGS}/discovery_run_{{name}}.log",
    benchmark:
        f"{BENCH}/discovery_run_{{name}}.tsv"
    resources:
        runtime=10,
        mem_mb=1000,
    script:
        STEP


rule discovery_batch:
    input:
        model=DISC_MODEL,
        grids=DISC_GRID_FILES,
    output:
        table="results/discovery/batch/{mode}.csv",
    wildcard_constraints:
        mode=one_of(DISC_MODES),
    params:
        mode=lambda wc: wc.mode,
        batch=lambda wc: batch_config(DISC_BATCH, wc.mode),
        settings=DISC["settings"],
    priority: PRIORITY["medium"]
    log:
        f"{LOGS}/discovery_batch_{{mode}}.log",
    benchmark:
        f"{BENCH}/discovery_batch_{{mode}}.tsv"
    resources:
        runtime=15,
        mem_mb=1000,
    script:
        STEP


rule discovery_confusion:
    input:
        tables=expand("results/discovery/batch/{mode}.csv", mode=DISC_MODES),
    output:
        confusion=report("results/discovery/confusion.csv", caption="../report/discovery_confusion.rst", category="7. Discrepancy discovery (beyond the paper)"),
        by_strength=report("results/discovery/accuracy_by_strength.csv", caption="../report/discovery_by_strength.rst", category="7. Discrepancy discovery (beyond the paper)"),
        cases=report("results/discovery/batch_cases.csv", caption="../report/discovery_batch_cases.rst", category="7. Discrepancy discovery (beyond the paper)"),
        figure=report("results/discovery/confusion.png", caption="../report/discovery_confusion_figure.rst", category="7. Discrepancy discovery (beyond the paper)"),
    params:
        candidates=DISC_CANDIDATES,
    log:
        f"{LOGS}/discovery_confusion.log",
    script:
        STEP
