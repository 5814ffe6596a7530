"""Workflow behaviour: determinism, resuming a killed run, minimal reruns, the cluster path, report captions.

Every test runs Snakemake on a scratch copy of the repository (the working tree's files, without
``results/``) with a reduced configuration (GA population 10 for 5 generations, two seeds, ...)
so each run takes seconds. The copy's ``src/`` is put first on PYTHONPATH, so its code is what runs.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
slow = pytest.mark.slow  # runs Snakemake (seconds to a minute); the rest are plain unit tests

# the biodynamic part of the default workflow: 12 jobs (audit, GA fit, 2 GA seed fits, spread, 2 converged
# fits (paper / physical bounds, main seed), refit, ensemble, tables, figures)
TARGETS = [
    "results/tables/data_audit.csv",
    "results/tables/table2_parameters.csv",
    "results/tables/fit_errors.csv",
    "results/tables/fit_seed_spread.csv",
    "results/figures/fig06_stht.png",
]
# a smaller part (4 jobs: audit, 2 seed fits, spread) for the runs that only need some jobs
PART = ["results/tables/data_audit.csv", "results/tables/fit_seed_spread.csv"]
RUN_TIMEOUT_S = 600

needs_snakemake = pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake is not on PATH")


def _reduce(cfg: dict) -> dict:
    cfg["fit"]["ga"].update(pop_size=10, n_gen=5, polish=False, seed=1)
    cfg["fit"]["seed_spread"]["seeds"] = [1, 2]
    cfg["fit"]["pareto"].update(pop_size=8, n_gen=3)
    cfg["fit"]["converged"].update(n_starts=8, max_iter=30, hop_chains=2, hop_children=2, hop_rounds=1, stall_rounds=1,
                                   hop_confirm=1, polish_top=2, polish_iter=50, slsqp_top=1, n_eq15_seeds=2)
    cfg["fit"]["ensemble"].update(n_walkers=40, n_burn=10, n_steps=20, thin=2, n_prior=50, map_iter=20)
    cfg["plots"]["n_points"] = 50
    return cfg


def _tree_files() -> list[str]:
    """Files of the working tree (tracked + untracked-not-ignored), without results/ and .snakemake/."""
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard", "--", ".",
                              ":(exclude)results", ":(exclude).snakemake"], cwd=REPO, capture_output=True,
                             check=True).stdout.decode()
        files = sorted({f for f in out.split("\0") if f})
    except (OSError, subprocess.CalledProcessError):
        skip = {"results", ".snakemake", ".git", "__pycache__", ".pytest_cache"}
        files = [p.relative_to(REPO).as_posix() for p in REPO.rglob("*")
                 if p.is_file() and not skip & set(p.relative_to(REPO).parts)]
    return [f for f in files if (REPO / f).is_file() or (REPO / f).is_symlink()]


def make_copy(dest: Path, **overrides) -> Path:
    """A scratch copy of the repository with the reduced config (``overrides``: dotted key -> value)."""
    for f in _tree_files():
        target = dest / f
        target.parent.mkdir(parents=True, exist_ok=True)
        if (REPO / f).is_symlink():  # the package-data links (src/seatvib/data/*) stay links
            target.symlink_to(os.readlink(REPO / f))
        else:
            shutil.copy2(REPO / f, target)
    cfg_path = dest / "config" / "config.yaml"
    cfg = _reduce(yaml.safe_load(cfg_path.read_text()))
    for key, value in overrides.items():
        *path, last = key.split(".")
        d = cfg
        for k in path:
            d = d[k]
        d[last] = value
    cfg_path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return dest


def set_config(root: Path, key: str, value) -> None:
    cfg_path = root / "config" / "config.yaml"
    cfg = yaml.safe_load(cfg_path.read_text())
    *path, last = key.split(".")
    d = cfg
    for k in path:
        d = d[k]
    d[last] = value
    cfg_path.write_text(yaml.safe_dump(cfg, sort_keys=False))


def _env(root: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(root / "src") + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    for k in ("SEATVIB_GIT_COMMIT", "SEATVIB_GIT_DIRTY", "SNAKEMAKE_PROFILE"):
        env.pop(k, None)
    return env


def snakemake(root: Path, *args: str, check: bool = True, timeout: float = RUN_TIMEOUT_S) -> subprocess.CompletedProcess:
    res = subprocess.run(["snakemake", *args], cwd=root, env=_env(root), capture_output=True, text=True,
                         timeout=timeout)
    if check and res.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed ({res.returncode}) in {root}:\n"
                             f"{res.stdout[-4000:]}\n{res.stderr[-6000:]}")
    return res


def planned_jobs(root: Path, *targets: str) -> dict[str, int]:
    """Rule -> job count of what ``snakemake -n`` would run (parsed from its 'Job stats' table)."""
    res = snakemake(root, "-n", *targets)
    text = res.stdout + res.stderr
    if "Nothing to be done" in text:
        return {}
    m = re.search(r"Job stats:\njob\s+count\n[-\s]+\n(.*?)\ntotal\s+(\d+)", text, re.S)
    assert m, f"no job stats in the dry-run output:\n{text[-3000:]}"
    jobs = {}
    for line in m.group(1).splitlines():
        name, count = line.split()
        jobs[name] = int(count)
    assert sum(jobs.values()) == int(m.group(2))
    return jobs


@slow
@needs_snakemake
def test_the_long_jobs_are_scheduled_first(tmp_path):
    """Rule priorities order the ready jobs longest first: the main physical converged fit, then the
    other physical fits, the paper-bounds fits, then the GA fits and the discovery batches; every other
    job has none (so a short job never keeps a core from a fit, and no fit is left to run alone at
    the end)."""
    root = make_copy(tmp_path / "wf")
    out = snakemake(root, "-n", "--forceall")
    text = out.stdout + out.stderr
    jobs = []
    for block in re.split(r"\n(?=(?:local)?rule \w+:)", text):
        m = re.match(r"(?:local)?rule (\w+):", block)
        if not m:
            continue
        wc = re.search(r"\n\s+wildcards: (.*)", block)
        pr = re.search(r"\n\s+priority: (\d+)", block)
        jobs.append((m.group(1), wc.group(1) if wc else "", int(pr.group(1)) if pr else 0))
    assert len(jobs) > 20
    main_seed = yaml.safe_load((root / "config/config.yaml").read_text())["fit"]["converged"]["seed"]

    def prio(rule, pred=lambda w: True):
        return {p for r, w, p in jobs if r == rule and pred(w)}

    main = prio("fit_converged", lambda w: "bounds=physical" in w and f"seed={main_seed}" in w)
    physical = prio("fit_converged", lambda w: "bounds=physical" in w and f"seed={main_seed}" not in w)
    paper = prio("fit_converged", lambda w: "bounds=paper" in w)
    medium = prio("fit_ga") | prio("fit_ga_seed") | prio("discovery_batch")
    rest = {p for r, w, p in jobs if r not in ("fit_converged", "fit_ga", "fit_ga_seed", "discovery_batch")}
    assert main and physical and paper and medium and rest
    assert min(main) > max(physical) and min(physical) > max(paper) and min(paper) > max(medium)
    assert min(medium) > max(rest) and rest == {0}


def digests(root: Path, pattern: str = "results/**/*") -> dict[str, str]:
    """SHA-256 of every result file (not logs / benchmarks / temporary files)."""
    out = {}
    for p in sorted(root.glob(pattern)):
        rel = p.relative_to(root).as_posix()
        if not p.is_file() or rel.startswith(("results/logs/", "results/benchmarks/")) or ".tmp" in p.name:
            continue
        out[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """A completed local run (-c2) of TARGETS with the reduced config."""
    root = make_copy(tmp_path_factory.mktemp("reference"))
    snakemake(root, "-c2", *TARGETS)
    return root


# ----------------------------------------------------------------------------- determinism
@pytest.fixture(scope="module")
def cluster_run(tmp_path_factory) -> Path:
    """The same config run again (PART), through --executor cluster-generic with the local submit script."""
    root = make_copy(tmp_path_factory.mktemp("cluster"))
    snakemake(root, *PART, "--workflow-profile", "profiles/local-cluster")
    return root


@slow
@needs_snakemake
def test_same_config_twice_gives_identical_outputs(reference, cluster_run):
    """Two independent runs of the same config and seeds (one local, one through the cluster executor)."""
    a, b = digests(reference), digests(cluster_run)
    assert {"results/tables/data_audit.csv", "results/tables/fit_seed_spread.csv",
            "results/fit/seeds/seed_2.csv", "results/tables/fit_seed_spread.csv.prov.json"} <= set(b)
    assert set(b) <= set(a)
    # tables, fit results and provenance records: byte-identical (the fully resumed run of
    # test_killed_run_resumes... compares every TARGETS output, figures included, the same way)
    assert sorted(k for k in b if a[k] != b[k]) == []


@slow
@needs_snakemake
def test_same_seed_through_another_rule_is_identical_and_another_seed_differs(reference):
    fit = (reference / "results/fit/ga_parameters.csv").read_bytes()  # rule fit_ga, ga.seed = 1
    assert fit == (reference / "results/fit/seeds/seed_1.csv").read_bytes()  # rule fit_ga_seed, seed 1
    assert fit != (reference / "results/fit/seeds/seed_2.csv").read_bytes()


# ----------------------------------------------------------------------------- cluster path
@slow
@needs_snakemake
def test_cluster_generic_runs_jobs_as_separate_submissions(cluster_run):
    state = cluster_run / ".snakemake" / "local-cluster"
    infos = sorted(state.glob("*.info"))
    requests = [dict(kv.split("=", 1) for kv in p.read_text().split()) for p in infos]
    names = sorted(r["name"] for r in requests)
    assert names == sorted(["audit_data", "fit_ga_seed", "fit_ga_seed", "seed_spread"])
    # every job ran and exited 0 under the "scheduler"
    assert all((p.with_suffix(".rc")).read_text().strip() == "0" for p in infos)
    # per-rule resources reach the submit command: the fits declare 30 min / 2000 MB, the rest get the defaults
    by_rule = {r["name"]: r for r in requests}
    assert by_rule["fit_ga_seed"]["mem_mb"] == "2000" and by_rule["fit_ga_seed"]["runtime_min"] == "30"
    assert by_rule["audit_data"]["mem_mb"] == "1000" and by_rule["audit_data"]["runtime_min"] == "10"
    rec = json.loads((cluster_run / "results/tables/fit_seed_spread.csv.prov.json").read_text())
    assert rec["rule"] == "seed_spread"
    assert [i["path"] for i in rec["inputs"]][:2] == ["results/fit/seeds/seed_1.csv", "results/fit/seeds/seed_2.csv"]


# ----------------------------------------------------------------------------- resume
def _start_and_kill(root: Path, sig: int, job_log: str, job_outputs: list[str], targets: list[str]) -> None:
    """Start ``snakemake -c2 targets``; once the job that writes ``job_log`` is running and not finished
    (its log exists, none of ``job_outputs`` does), freeze the whole run (SIGSTOP to its process group,
    so the state cannot change any more), confirm the state, and send ``sig`` to the group."""
    proc = subprocess.Popen(["snakemake", "-c2", *targets], cwd=root, env=_env(root), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + RUN_TIMEOUT_S

    def running() -> bool:
        return (root / job_log).exists() and not any((root / o).exists() for o in job_outputs)

    try:
        while True:
            assert proc.poll() is None, f"the run ended before the job of {job_log} was seen running"
            assert time.monotonic() < deadline, f"{job_log} never appeared"
            if running():
                os.killpg(proc.pid, signal.SIGSTOP)  # snakemake and its jobs stop where they are
                if running() and proc.poll() is None:
                    break
                os.killpg(proc.pid, signal.SIGCONT)  # finished between the check and the stop: keep watching
            time.sleep(0.01)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, sig)  # snakemake and its running jobs
            if sig != signal.SIGKILL:
                os.killpg(proc.pid, signal.SIGCONT)  # a stopped process handles SIGTERM once continued
        proc.wait(timeout=120)


@slow
@needs_snakemake
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_killed_run_resumes_without_corrupt_outputs(tmp_path, reference, sig):
    """Kill the run (and its jobs) while a GA job runs; the rerun completes and matches an uninterrupted run.

    SIGTERM (Ctrl-C, a scheduler's cancel): plain ``snakemake -c2`` resumes. SIGKILL (OOM killer, node
    loss): Snakemake's lock survives and must be released once with ``snakemake --unlock``; the
    outputs of the killed jobs are marked incomplete and regenerated (rerun-incomplete in profiles/default).
    """
    root = make_copy(tmp_path)
    seed2 = ["results/fit/seeds/seed_2.csv", "results/fit/seeds/seed_2.json", "results/fit/seeds/seed_2_history.csv"]
    _start_and_kill(root, sig, "results/logs/fit_ga_seed_2.log", seed2, PART)  # killed while this GA job runs
    assert not any((root / o).exists() for o in seed2), "the GA job finished before it was killed"
    assert not (root / "results/tables/fit_seed_spread.csv").exists(), "the run finished before it was killed"
    # no corrupt output: every file the killed run left (outputs and provenance records) is complete,
    # i.e. byte-identical to the reference run's (atomic writes; determinism makes this checkable)
    ref = digests(reference)
    left = digests(root)
    assert sorted(k for k, v in left.items() if ref.get(k) != v) == []
    locks = list((root / ".snakemake" / "locks").glob("*")) if (root / ".snakemake" / "locks").exists() else []
    if sig == signal.SIGKILL:
        assert locks, "a hard kill leaves Snakemake's lock behind"
        snakemake(root, "--unlock")
    else:
        assert locks == [], "a terminated Snakemake releases its lock"
    # resume; after SIGTERM also finish the rest of TARGETS (a full second run: figures included)
    targets = TARGETS if sig == signal.SIGTERM else PART
    snakemake(root, "-c2", *targets)
    assert planned_jobs(root, *targets) == {}
    a, b = digests(reference), digests(root)
    if sig == signal.SIGTERM:
        assert set(a) == set(b)
    assert "results/tables/fit_seed_spread.csv" in b and set(b) <= set(a)
    assert sorted(k for k in b if a[k] != b[k]) == []


# ----------------------------------------------------------------------------- minimal reruns
@pytest.fixture()
def finished(tmp_path, reference) -> Path:
    root = tmp_path / "finished"
    shutil.copytree(reference, root, symlinks=True)  # copy2 keeps mtimes; .snakemake metadata is relative
    return root


# expected reruns, derived from the params each rule declares in workflow/rules/biodynamics.smk:
# a changed value reruns the rules that take it as a param, plus everything downstream of their outputs
RERUN_CASES = [
    ("plots.n_points", 60, {"biodynamic_figures": 1}),
    ("audit.rel_tol", 0.1, {"audit_data": 1}),
    ("fit.seed_spread.seeds", [1, 2, 3], {"fit_ga_seed": 1, "seed_spread": 1}),
    ("fit.ga.n_gen", 6, {"fit_ga": 1, "fit_ga_seed": 2, "seed_spread": 1, "fit_tables": 1, "biodynamic_figures": 1}),
]


@slow
@needs_snakemake
def test_unchanged_config_reruns_nothing(finished):
    assert planned_jobs(finished, *TARGETS) == {}


@slow
@needs_snakemake
@pytest.mark.parametrize("key,value,expected", RERUN_CASES, ids=[c[0] for c in RERUN_CASES])
def test_config_change_reruns_exactly_the_dependent_rules(finished, key, value, expected):
    set_config(finished, key, value)
    jobs = planned_jobs(finished, *TARGETS)
    jobs.pop("all", None)
    assert jobs == expected


# ----------------------------------------------------------------------------- report
#: an output without a paper counterpart says so explicitly
NO_COUNTERPART = r"no paper counterpart|[Bb]eyond the paper"
#: outputs that are not a paper figure or table but one ride's version of one, and what they must name
SPECIFIC_REFERENCE = {
    "results/tables/transmitted_{sc}.csv": r"Tables 3[–-]5",
    "results/tables/transmissibility_{sc}.csv": r"Table 6",
    "results/tables/transmitted_realisations_{sc}.csv": r"Tables 3[–-]5",
    "results/tables/transmissibility_ensemble_draws.csv": r"Table 6",
    "results/figures/scenarios/{sc}_seat.png": r"Figs 2[–-]4",
    "results/figures/scenarios/{sc}_transmitted.png": r"Figs 9[–-]26",
    "results/figures/scenarios/{sc}_transmissibility.png": r"Figs 27[–-]32",
    "results/tables/fit_errors.csv": r"Figs 6[–-]8",  # the J_i of the curves of Figs 6-8
    "results/replication.html": r"[Ee]ach claim of the paper",
}
#: captions that do not yet say what they reproduce (workflow/report/ is outside this test's files):
#: each needs the words "no paper counterpart". Remove an entry once its caption is fixed - the test
#: fails on an entry that has become good as well as on any other caption that is not.
CAPTIONS_TO_FIX: dict[str, str] = {}  # output -> caption known not to name what it reproduces (none)


@pytest.fixture(scope="module")
def report_items() -> list[dict]:
    """Every output wrapped in report(...), read from the parsed workflow through Snakemake's API."""
    res = subprocess.run([sys.executable, str(REPO / "tools" / "report_coverage.py"), "--root", str(REPO), "--list-json"],
                         env=_env(REPO), capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    assert res.returncode == 0, res.stderr[-4000:]
    items = json.loads(res.stdout)
    for it in items:
        it["output"] = re.sub(r"\{(\w+),[^}]*\}", r"{\1}", it["output"])  # drop the wildcard constraints
    return items


def _expected_reference(output: str) -> str:
    from seatvib.report.figures.table import FIGURES, figure_path

    for k, f in FIGURES.items():
        if output == figure_path(f):
            return rf"\bFig\. ?{int(k[3:])}\b"
    m = re.fullmatch(r"results/tables/table(\d)_.*\.csv", output)
    if m:
        return rf"\bTable {m.group(1)}\b"
    # the ride chunks list each scenario's files explicitly: map them back to their {sc} pattern
    for pattern, ref in SPECIFIC_REFERENCE.items():
        if "{sc}" in pattern and re.fullmatch(re.escape(pattern).replace(r"\{sc\}", r"[A-Za-z0-9_-]+"), output):
            return ref
    return SPECIFIC_REFERENCE.get(output, NO_COUNTERPART)


def test_report_items_cover_the_figure_table_and_the_paper_tables(report_items):
    from seatvib.report.figures.table import BIODYNAMIC_KINDS, FIGURES, figure_path

    by_output = {it["output"]: it for it in report_items}
    assert len(by_output) == len(report_items)  # one report() per output
    for k, f in FIGURES.items():
        it = by_output.get(figure_path(f))
        assert it, f"{figure_path(f)} (paper {k}) is not a report item"
        assert it["rule"] == ("biodynamic_figures" if f.kind in BIODYNAMIC_KINDS else "paper_figures")
        assert Path(it["caption"]) == REPO / "workflow" / "report" / f"{k}.rst"
        assert it["category"] == ("3. Biodynamic model" if f.kind in BIODYNAMIC_KINDS else "5. Passenger responses")
    outs = set(by_output)
    assert {"results/tables/table2_parameters.csv", "results/tables/table6_transmissibility.csv",
            "results/replication.html", "results/discovery/confusion.csv",
            "results/discovery/accuracy_by_strength.csv", "results/tables/comfort.csv"} <= outs
    assert sum(bool(re.fullmatch(r"results/tables/table[345]_transmitted_\w+\.csv", o)) for o in outs) == 3
    # every config scenario's tables and figures are report items of its ride chunk
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    for sc in cfg["scenarios"]:
        for f in (f"results/tables/transmitted_{sc['name']}.csv", f"results/figures/scenarios/{sc['name']}_seat.png"):
            assert by_output[f]["rule"].startswith("rides__"), f


def test_every_report_output_has_a_real_caption(report_items):
    """Each report(...) output names an existing caption that is not a placeholder, in a numbered
    category, and says what it reproduces with a specific reference (the paper figure/table of that
    output, the paper figures/tables a per-ride output is a version of) or that it has no paper counterpart."""
    bad = {}
    for it in report_items:
        out, cap = it["output"], Path(it["caption"] or "")
        assert cap.is_file(), f"{out}: caption {cap} does not exist"
        text = cap.read_text()
        assert "TODO" not in text and len(text) > 150, f"{cap.name} ({out}) is a placeholder"
        assert re.match(r"\d+\. \S", it["category"] or ""), f"{out}: category {it['category']!r} is not a numbered section"
        if not re.search(_expected_reference(out), text):
            bad[out] = cap.name
    assert bad == CAPTIONS_TO_FIX, (
        "captions that do not name what they reproduce (pattern of each: see _expected_reference): "
        + ", ".join(f"{o} -> {c}" for o, c in sorted(bad.items()) if o not in CAPTIONS_TO_FIX)
        + "; fixed, remove from CAPTIONS_TO_FIX: " + ", ".join(o for o in CAPTIONS_TO_FIX if o not in bad))


def test_every_caption_renders_cleanly_with_only_what_its_job_has(report_items):
    """Each caption through Jinja as the report renders it (snakemake.config, snakemake.wildcards), but
    strict: a name its job does not have fails instead of vanishing (the ride chunks have no
    wildcards, so a caption citing ``snakemake.wildcards.sc`` rendered "scenario **" there), and the
    result must be reStructuredText docutils reads without a warning."""
    import io
    import warnings
    from types import SimpleNamespace

    import jinja2
    from docutils.core import publish_parts

    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    env = jinja2.Environment(undefined=jinja2.StrictUndefined)
    problems = {}
    for it in report_items:
        cap = Path(it["caption"])
        wc = SimpleNamespace(**{w: "X" for w in re.findall(r"\{(\w+)\}", it["output"])})
        try:
            text = env.from_string(cap.read_text()).render(snakemake=SimpleNamespace(config=cfg, wildcards=wc))
        except jinja2.UndefinedError as e:
            problems[it["output"]] = f"{cap.name}: {e}"
            continue
        err = io.StringIO()
        with warnings.catch_warnings():   # docutils' own notice that writer_name is going
            warnings.simplefilter("ignore", PendingDeprecationWarning)
            publish_parts(text, writer_name="html", settings_overrides={"warning_stream": err, "report_level": 2})
        if err.getvalue():
            problems[it["output"]] = f"{cap.name}: {err.getvalue().strip()}"
    assert problems == {}, "\n".join(f"{o}: {m}" for o, m in sorted(problems.items()))


# ----------------------------------------------------------------------------- sweep generator
def test_sweep_is_the_full_factorial_with_unique_wildcard_safe_names():
    from seatvib.workflow.sweep import make_scenarios

    sc = make_scenarios(["C", "D", "G"], [20, 50, 70], seeds=[1, 2, 3, 4], duration_s=30, coherence="independent")
    assert len(sc) == 3 * 3 * 4
    combos = {(s["road_class"], s["speed_kmh"], s["seed"]) for s in sc}
    assert combos == {(c, float(v), s) for c in "CDG" for v in (20, 50, 70) for s in (1, 2, 3, 4)}
    names = [s["name"] for s in sc]
    assert len(set(names)) == len(names) and all(re.fullmatch(r"[A-Za-z0-9_]+", n) for n in names)
    assert sc[0] == {"name": "C_020_s1", "road_class": "C", "speed_kmh": 20.0, "duration_s": 30.0, "seed": 1,
                     "coherence": "independent", "n_road_realisations": 1}
    assert make_scenarios(pairs=[("D", 7.5)], seeds=[2])[0]["name"] == "D_007p5_s2"
    assert all(s["figures"] is False for s in make_scenarios(["C"], [50], seeds=[1, 2], figures=False))


def test_sweep_sets_the_chunk_count_from_its_size():
    from seatvib.workflow.config import load_config
    from seatvib.workflow.parse import ride_chunks
    from seatvib.workflow.sweep import sweep_buckets, sweep_configs

    assert [sweep_buckets(n) for n in (1, 10, 50, 51, 1000)] == [2, 2, 2, 3, 40]
    assert sweep_buckets(1000, rides_per_chunk=200) == 5
    with pytest.raises(ValueError, match="rides_per_chunk"):
        sweep_buckets(10, rides_per_chunk=0)
    base = load_config(REPO / "config" / "config.yaml")
    cfg = sweep_configs(base, dict(road_classes=["C", "D", "E", "F", "G"], speeds_kmh=[20, 50], seeds=range(1, 11),
                                   figures=False))[None]
    assert cfg["chunks"]["scenario_buckets"] == 4 and cfg["chunks"]["map_buckets"] == base["chunks"]["map_buckets"]
    chunks = ride_chunks(cfg["scenarios"], cfg["chunks"]["scenario_buckets"], "b")
    assert chunks["paper"] == [s["name"] for s in base["scenarios"]]  # the base's rides keep their own chunk
    assert sum(len(v) for k, v in chunks.items() if k != "paper") == 100 and len(chunks) == 5


@pytest.mark.parametrize("kwargs,msg", [
    (dict(road_classes=["Z"], speeds_kmh=[50]), "road_class"),
    (dict(road_classes=["C"], speeds_kmh=[0]), "speed_kmh"),
    (dict(road_classes=["C"], speeds_kmh=[50], seeds=[-1]), "seed"),
    (dict(road_classes=["C"], speeds_kmh=[50], seeds=[1.5]), "seed"),
    (dict(road_classes=["C"], speeds_kmh=[50], duration_s=-3), "duration_s"),
    (dict(road_classes=["C"], speeds_kmh=[50], coherence="half"), "coherence"),
    (dict(road_classes=["C", "C"], speeds_kmh=[50]), "duplicate"),
    (dict(), "road_classes"),
])
def test_sweep_rejects_bad_input_naming_the_field(kwargs, msg):
    from seatvib.workflow.sweep import make_scenarios

    with pytest.raises(ValueError, match=msg):
        make_scenarios(**kwargs)


def test_sweep_configs_validate_against_the_workflow_schema_and_split_body_sets():
    from seatvib.workflow.config import load_config
    from seatvib.workflow.sweep import sweep_configs

    base = load_config(REPO / "config" / "config.yaml")
    assert base["scenarios"] and set(base["paper_scenarios"]) == {"C", "D", "G"}
    n_base = len(base["scenarios"])
    kw = dict(pairs=[("C", 70), ("D", 50), ("G", 20)], seeds=[1, 2])
    one = sweep_configs(base, kw)  # validated inside
    assert list(one) == [None]
    cfg = one[None]
    assert len(cfg["scenarios"]) == n_base + 6
    assert cfg["scenarios"][:n_base] == base["scenarios"] and cfg["paper_scenarios"] == base["paper_scenarios"]
    alone = sweep_configs(base, kw, include_base=False)[None]
    assert len(alone["scenarios"]) == 6 and alone["paper_scenarios"] == {"C": "C_070_s1", "D": "D_050_s1", "G": "G_020_s1"}
    with pytest.raises(ValueError, match="paper_scenarios"):
        sweep_configs(base, dict(road_classes=["A"], speeds_kmh=[90]), include_base=False)
    two = sweep_configs(base, kw, bodies=["refit", "published"])
    assert two["published"]["passenger"]["body"] == "published"
    names = {b: {s["name"] for s in c["scenarios"]} for b, c in two.items()}
    assert not names["refit"] & names["published"]  # both configs can share one results/ directory
    assert all(v.endswith("_published") for v in two["published"]["paper_scenarios"].values())
    assert len(base["scenarios"]) == n_base  # the base config is not modified


@slow
@needs_snakemake
def test_sweep_cli_writes_a_config_snakemake_accepts(tmp_path):
    """The generated file, layered over the default config with --configfile, gives a valid DAG."""
    root = make_copy(tmp_path / "repo")
    out = root / "sweep.yaml"
    res = subprocess.run([sys.executable, "-m", "seatvib.workflow.sweep", "--roads", "A", "C", "--speeds", "30", "90",
                          "--seeds", "1-2", "-o", str(out)], cwd=root, env=_env(root), capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    cfg = yaml.safe_load(out.read_text())
    new = [s["name"] for s in cfg["scenarios"] if s["name"].endswith(("_s1", "_s2"))]
    assert len(new) == 8
    dry = snakemake(root, "-n", "results/tables/ride_A_030_s1.csv", "results/tables/ride_C_090_s2.csv",
                    "--configfile", "sweep.yaml")
    assert "ride_A_030_s1" in dry.stdout + dry.stderr
