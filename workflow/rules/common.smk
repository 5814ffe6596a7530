# Shared by all rule files - config validation (before any job), the step bridge, log/benchmark
# folders, the output lists rule all and the report collect, and the params shared by several rules.
# Helpers that need more than the config live in seatvib.workflow.parse (light, no numerics).
from pathlib import Path

from seatvib.workflow.config import validate_config
from seatvib.workflow.parse import METRIC_KEYS, chunk_runtime_min, chunks_config, one_of

validate_config(config, schema_path=Path(workflow.basedir, "workflow/schemas/config.schema.yaml"), source="config")

STEP = "../scripts/step.py"
LOGS = "results/logs"
BENCH = "results/benchmarks"

# every rule file registers its final targets here; rule all requests them
FINAL_TARGETS = []

# tables the replication report reads; rule files add theirs (report.smk defines the rule)
REPLICATION_INPUTS = {}

# the fitted body model (topology) and its refit parameters: what the ride, passenger and comfort rules drive
FIT_MODEL = config["models"][config["fit"]["model"]]
BODY_INPUTS = {"model": FIT_MODEL, "refit": "results/fit/refit_parameters.csv"}


def all_outputs():
    return FINAL_TARGETS


def converged(bounds, seed, ext):
    """Output of rule fit_converged for one bound set ('paper' / 'physical') and seed."""
    return f"results/fit/converged/{bounds}_seed{seed}.{ext}"


# Scheduling: the long jobs first (longest-processing-time order), so that the short ones fill the
# cores at the end instead of one converged fit running alone while the other core idles (the
# clean rebuild of 2026-12-17 ended with 3 min of one fit alone). Measured job times
# (results/benchmarks/): a converged fit 100-180 s (the physical ones longer), the GA fits and
# the discovery batches 15-60 s, every other job under 20 s. The main physical fit goes first:
# the refit and everything downstream of it wait for it. Priorities only order ready jobs; no
# output depends on them.
PRIORITY = {"main_fit": 40, "physical_fit": 30, "paper_fit": 20, "medium": 10}


def fit_priority(wildcards):
    """The priority of a converged fit job (see PRIORITY)."""
    if wildcards.bounds == "physical":
        main = int((config["fit"].get("converged") or {}).get("seed", 1))
        return PRIORITY["main_fit"] if int(wildcards.seed) == main \
            else PRIORITY["physical_fit"]
    return PRIORITY["paper_fit"]


def fit_params():
    """The config values the fit rules depend on (params, so changing them reruns the fit)."""
    f = config["fit"]
    return {"bounds": f["bounds"], "total_mass_kg": f["total_mass_kg"]}


# rides run in chunks (ride.smk, comfort.smk): the bucket counts of config/README.md "Chunks"
CHUNKS = chunks_config(config)
# the comfort: keys the ISO 2631-1 metrics depend on (every ride chunk writes its rides' comfort tables)
COMFORT_METRICS = {k: config["comfort"][k] for k in METRIC_KEYS}


def rides_params(scenarios):
    """params of a chunk of rides; one definition for the scenario chunks and the comfort-map chunks.

    ``scenarios``: the chunk's scenario dicts, in order (its outputs are lists in the same order).
    """
    return {
        "scenarios": list(scenarios),
        "roads": config["roads"],
        "vehicle": config["vehicle"],
        "body": config["passenger"]["body"],
        "settle_s": config["passenger"]["settle_s"],
        "metrics": COMFORT_METRICS,
    }


def rides_resources(scenarios):
    """Cluster resources of a chunk: runtime grows with its simulated time (parse.chunk_runtime_min);
    memory: a chunk peaks at ~300 MB (results/benchmarks max_rss), one ride at a time."""
    return {"runtime": chunk_runtime_min([s["duration_s"] for s in scenarios]), "mem_mb": 1000}


def reported(files, captions):
    """A chunk's named outputs (kind -> paths) with the report() flag on the kinds in ``captions``
    (kind -> (caption file, category))."""
    return {k: [report(p, caption=captions[k][0], category=captions[k][1]) for p in v] if k in captions else v
            for k, v in files.items()}
