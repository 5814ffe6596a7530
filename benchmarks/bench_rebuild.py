"""Whole-workflow throughput: clean rebuild, adding one scenario, sweeps of 10 / 100 / 1000 rides.

    python benchmarks/bench_rebuild.py [--smoke] [--runs 1] [--sizes 10 100 1000] [--base-sizes 10 100]
                                       [--base REV] [--cores 2] [--parts startup clean add sweep slurm perride]

Sides (the same measurements, interleaved run by run as ``benchmarks/timing.py`` does):

* ``new``: this working tree (the rides in chunks: one job per chunk of scenarios / comfort-map
  points, what-ifs one job per road, step modules imported lazily);
* ``base``: the code before the chunks, ``git archive REV`` (default: the merge base of HEAD and
  ``main``, printed in the result), with its own config and its own sweep generator;
* ``new+figures`` (sweeps only): the new code with the sweep's per-scenario figures kept
  (``seatvib sweep --figures``), so the ratio to ``base`` is like with like (the base always draws
  them); ``new`` sweeps use the generator's default (no per-scenario figures; every table is written).

Parts (``--parts``):

1. ``startup``: what one job pays before its work, a fresh ``python`` importing the step of a rule
   through the registry (the new registry imports only that rule's step module; the base imports
   every step module) - rules ``comfort_paper``, ``replication_report``, ``rides`` (a ride chunk).
2. ``clean``: ``snakemake -c<cores>`` from clean in a scratch copy (as ``tools/rebuild_clean.sh``:
   the tree's files without results/, PYTHONPATH at the copy's src/), the jobs it ran and the job
   time by rule family from ``results/benchmarks/*.tsv``. Set-up (the copy) outside the timed region.
3. ``add``: in the finished copy, one more scenario (``E40r<k>``: class E, 40 km/h, 60 s) appended
   to the config, then ``snakemake -c<cores>``; each run adds another one.
4. ``sweep``: a sweep config (road classes C D E F G x 20, 50 km/h x N/10 seeds, 60 s, added to the
   paper's rides; ``seatvib sweep``) run with ``snakemake -c<cores> --configfile`` on a copy of the
   finished default build (set-up outside the timed region): wall time, cost per scenario, its
   growth from the smallest to the largest size, the disk the sweep adds.
5. ``slurm``: the largest sweep dry-run through ``profiles/slurm`` (job groups), from clean and on
   top of the finished build: how many cluster jobs it would submit (needs
   ``snakemake-executor-plugin-slurm``; no cluster needed).
6. ``perride``: in process, the cost of one chunk ride (road, ride, passenger, comfort; with and
   without the three figures) against ride duration and output rate (for the README's scaling note).

Whole rebuilds and sweeps are long: ``--runs`` defaults to 1 for them (no warm-up run: a warm-up of
a clean rebuild is a second clean rebuild); ``add`` and ``startup`` use ``--runs`` (default 1,
at least 3 for ``startup``) after ``--warmup``. ``--smoke``: a reduced config (GA 10 x 5, no
discovery, a 1-point comfort map, 12 s rides), targets restricted to the ride and comfort part,
sweeps of 2 rides, scratch output. Writes benchmarks/results/bench_rebuild.md.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))

from timing import Timing, bench_args, bench_parser, headline, load_average, load_note, write_result  # noqa: E402

SMOKE_TARGETS = ["results/tables/comfort.csv", "results/tables/comfort_map.csv", "results/tables/table3_transmitted_C70.csv"]
PARTS = ("startup", "clean", "add", "sweep", "slurm", "perride")


# ----------------------------------------------------------------------------- scratch copies
def _git(*args: str, cwd: Path = REPO) -> str:
    return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, check=True).stdout.strip()


def copy_worktree(dest: Path) -> None:
    """The working tree's files (tracked + untracked-not-ignored) without results/ and .snakemake/."""
    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard", "--", ".",
                          ":(exclude)results", ":(exclude).snakemake"], cwd=REPO, capture_output=True,
                         check=True).stdout.decode()
    for f in sorted({f for f in out.split("\0") if f}):
        src = REPO / f
        if src.is_symlink():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            (dest / f).symlink_to(os.readlink(src))
        elif src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)


def copy_revision(dest: Path, rev: str) -> None:
    """``git archive rev`` without results/ into ``dest``."""
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryFile() as fh:
        subprocess.run(["git", "archive", "--format=tar", rev], cwd=REPO, stdout=fh, check=True)
        fh.seek(0)
        with tarfile.open(fileobj=fh) as tar:
            members = [m for m in tar.getmembers() if not m.name.startswith(("results/", ".snakemake/"))]
            tar.extractall(dest, members=members, filter="tar")


def reduce_config(root: Path, smoke: bool) -> None:
    """Smoke: GA 10 x 5, two seed fits, tiny Pareto, tiny converged fits and ensembles, a 1-point comfort map,
    no what-ifs, 12 s rides on 2 roads."""
    if not smoke:
        return
    p = root / "config" / "config.yaml"
    cfg = yaml.safe_load(p.read_text())
    cfg["fit"]["ga"].update(pop_size=10, n_gen=5, polish=False)
    cfg["fit"]["seed_spread"]["seeds"] = [2]
    cfg["fit"]["pareto"].update(pop_size=8, n_gen=3)
    cfg["plots"]["n_points"] = 50
    for s in cfg["scenarios"]:
        s["duration_s"] = 12
    cfg["comfort"]["map"].update(road_classes=["C"], speeds_kmh=[40], duration_s=12)
    cfg["comfort"]["seat_whatif"] = {}
    # the converged fits, their ensemble and the ride's body ensemble (where the side's config has them)
    if "converged" in cfg["fit"]:
        cfg["fit"]["converged"].update(n_starts=12, max_iter=40, hop_chains=2, hop_rounds=1, polish_top=2,
                                       polish_iter=60, slsqp_top=1, n_eq15_seeds=2)
    if "ensemble" in cfg["fit"]:
        cfg["fit"]["ensemble"].update(n_burn=40, n_steps=40, n_prior=50)
    ride = cfg.get("ride")
    if isinstance(ride, dict):
        for key, v in (("n_road_realisations", 2), ("ensemble_draws", 20), ("ensemble_coupled_check", 1)):
            if key in ride:
                ride[key] = v
    p.write_text(yaml.safe_dump(cfg, sort_keys=False))


def side_env(root: Path, commit: str) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(root / "src")
    env["SEATVIB_GIT_COMMIT"], env["SEATVIB_GIT_DIRTY"] = commit, "1"
    env.pop("SNAKEMAKE_PROFILE", None)
    for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(v, "1")
    return env


def snakemake(root: Path, env: dict, *args: str, timeout: float = 6 * 3600) -> str:
    res = subprocess.run(["snakemake", *args], cwd=root, env=env, capture_output=True, text=True, timeout=timeout)
    if res.returncode != 0:
        raise RuntimeError(f"snakemake {' '.join(args)} failed in {root}:\n{res.stdout[-3000:]}\n{res.stderr[-5000:]}")
    return res.stdout + res.stderr


def jobs_done(text: str) -> int:
    m = re.findall(r"(\d+) of (\d+) steps \(100%\) done", text)
    return int(m[-1][1]) if m else 0


def job_seconds(root: Path) -> dict[str, float]:
    """Sum of the ``s`` column of results/benchmarks/*.tsv, by rule family (the part before ``__``/``_<wildcard>``)."""
    out: dict[str, float] = {}
    for p in sorted((root / "results" / "benchmarks").glob("*.tsv")):
        lines = p.read_text().splitlines()
        if len(lines) < 2:
            continue
        s = float(lines[1].split("\t")[0])
        stem = p.stem
        fam = ("ride chunks (rides__*)" if stem.startswith("rides__") else
               "comfort-map chunks" if stem.startswith("comfort_map_rides__") else
               "comfort-map rides (per point)" if stem.startswith("comfort_map_ride") else
               "rides (per scenario)" if stem.startswith("ride_") else
               "seat what-ifs" if stem.startswith("comfort_whatif") else
               "discovery" if stem.startswith("discovery") else
               "GA fits" if stem.startswith(("fit_ga", "pareto")) else stem)
        out[fam] = out.get(fam, 0.0) + s
    return out


def du_bytes(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file() and not p.is_symlink())


def interleaved(sides: dict, runs: int, warmup: int) -> dict[str, Timing]:
    """``sides``: name -> (setup(run_index) -> state, run(state) -> result). Setup is outside the timed
    region; run 1 of every side, then run 2 ... (as timing.compare); the same number of runs each."""
    times: dict[str, list[float]] = {k: [] for k in sides}
    results: dict[str, object] = {}
    load0 = load_average()
    k = 0
    for _ in range(warmup):
        for name, (setup, run) in sides.items():
            run(setup(k))
        k += 1
    for _ in range(runs):
        for name, (setup, run) in sides.items():
            state = setup(k)
            t0 = time.perf_counter()
            results[name] = run(state)
            times[name].append(time.perf_counter() - t0)
        k += 1
    load1 = load_average()
    return {n: Timing(times[n], warmup, results.get(n), load0, load1) for n in sides}


def ratio_cell(slow: Timing | None, fast: Timing | None) -> str:
    if slow is None or fast is None:
        return "–"
    return f"{slow.median / fast.median:.2f}×"


# ----------------------------------------------------------------------------- the benchmark
class Side:
    def __init__(self, name: str, template: Path, commit: str, targets: list[str]):
        self.name, self.template, self.commit, self.targets = name, template, commit, targets
        self.env = side_env(template, commit)
        self.finished: Path | None = None   # the finished clean build (then the one-more-scenario runs)
        self.pristine: Path | None = None   # a copy of the finished clean build, for the sweeps

    def fresh(self, dest: Path) -> Path:
        if dest.exists():
            shutil.rmtree(dest)
        shutil.copytree(self.template, dest, symlinks=True)
        self.env = side_env(dest, self.commit)
        return dest

    def use(self, root: Path) -> dict:
        return side_env(root, self.commit)


def sweep_args(n: int, smoke: bool) -> list[str]:
    if smoke:
        return ["--roads", "C", "--speeds", "50", "--seeds", f"1-{n}", "--duration-s", "12"]
    if n % 10:
        raise ValueError(f"--sizes: expected multiples of 10 (5 road classes x 2 speeds x seeds), got {n}")
    return ["--roads", "C", "D", "E", "F", "G", "--speeds", "20", "50", "--seeds", f"1-{n // 10}"]


def write_sweep(root: Path, env: dict, n: int, smoke: bool, figures: bool, new_code: bool) -> Path:
    out = root / f"sweep_{n}{'_fig' if figures else ''}.yaml"
    extra = ["--figures"] if (figures and new_code) else []
    res = subprocess.run([sys.executable, "-m", "seatvib.workflow.sweep", *sweep_args(n, smoke), *extra, "-o", str(out)],
                         cwd=root, env=env, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"seatvib sweep failed in {root}: {res.stderr[-2000:]}")
    return out


def new_targets(root: Path, side: "Side", sweep: Path | None = None) -> list[str]:
    """With restricted targets (smoke): also the comfort tables of the rides the config or the sweep adds."""
    if not side.targets:
        return []
    cfg = yaml.safe_load(((sweep if sweep is not None else root / "config" / "config.yaml")).read_text())
    return [f"results/comfort/comfort_{s['name']}.csv" for s in cfg["scenarios"]]


def count_cluster_jobs(text: str) -> tuple[int, int, int]:
    """(group submissions, jobs inside groups, jobs submitted alone) of a dry run's job listing."""
    groups = inside = alone = 0
    for ln in text.splitlines():
        if "Group job " in ln:
            groups += 1
        m = re.match(r"^(\s*)(?:local)?rule (\S+):", ln)
        if m:
            if m.group(1):
                inside += 1
            elif m.group(2) != "all":
                alone += 1
    return groups, inside, alone


def main(argv=None) -> int:
    ap = bench_parser(__doc__, runs=1)
    ap.add_argument("--sizes", nargs="+", type=int, default=[10, 100, 1000], help="sweep sizes (new code)")
    ap.add_argument("--base-sizes", nargs="+", type=int, default=None,
                    help="sweep sizes for the base code and new+figures (default: --sizes)")
    ap.add_argument("--base", default=None, help="revision of today's code (default: merge-base HEAD main)")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--add-runs", type=int, default=None, help="timed runs of the one-more-scenario part (default --runs)")
    ap.add_argument("--parts", nargs="+", choices=PARTS, default=list(PARTS))
    ap.add_argument("--no-base", action="store_true", help="measure the new code only")
    ap.add_argument("--keep", type=Path, default=None, help="keep the scratch copies in this directory")
    ap.add_argument("--finished-new", type=Path, default=None,
                    help="instead of timing a clean rebuild, start the add/sweep parts from a copy of this finished "
                         "build of the new code (e.g. one made by tools/rebuild_clean.sh)")
    ap.add_argument("--finished-base", type=Path, default=None, help="the same for the base code")
    args = bench_args(parser=ap, argv=argv)
    smoke = args.smoke
    if smoke:
        args.sizes = [2]
        args.base_sizes = [2]
    base_sizes = args.sizes if args.base_sizes is None else args.base_sizes
    head = _git("rev-parse", "HEAD")
    base_rev = args.base or _git("merge-base", "HEAD", "main")
    base_rev = _git("rev-parse", base_rev)
    dirty = bool(_git("status", "--porcelain", "--", ".", ":(exclude)results"))
    tmp = Path(tempfile.mkdtemp(prefix="seatvib-bench-rebuild-", dir=args.keep))
    cores = str(args.cores)
    lines: list[str] = []
    notes: list[str] = []
    heads: list[str] = []   # the headline rows (new against base, where both were timed)
    try:
        new_t, base_t = tmp / "new_template", tmp / "base_template"
        new_t.mkdir()
        copy_worktree(new_t)
        reduce_config(new_t, smoke)
        sides = {"new": Side("new", new_t, head, SMOKE_TARGETS if smoke else [])}
        if not args.no_base:
            copy_revision(base_t, base_rev)
            reduce_config(base_t, smoke)
            sides["base"] = Side("base", base_t, base_rev, SMOKE_TARGETS if smoke else [])
        quiet = ["-q", "rules"]

        lines += ["# Whole-workflow throughput: clean rebuild, one more scenario, sweeps", "",
                  "Machine and load: at the end of this file.", "",
                  f"Sides: *new* = this tree (HEAD {head[:10]}{', with uncommitted changes' if dirty else ''})"
                  + (f"; *base* = `git archive {base_rev[:10]}` (the code before the ride chunks, its own config and "
                     f"sweep generator)" if "base" in sides else " only (`--no-base`)")
                  + f". `snakemake -c{cores}`; BLAS one thread per job. "
                  + ("**Smoke run**: reduced config and targets, tiny sweeps - not a measurement." if smoke else ""),
                  ""]

        # ------------------------------------------------------------------ 1. start-up
        if "startup" in args.parts:
            code_new = {"comfort_paper": "import seatvib.workflow.registry as r; r.STEPS['comfort_paper'].resolve()",
                        "replication_report": "import seatvib.workflow.registry as r; r.STEPS['replication_report'].resolve()",
                        "rides": "import seatvib.workflow.registry as r; r.STEPS['rides'].resolve(); "
                                 "import seatvib.studies.comfort, seatvib.vehicle, seatvib.passenger, seatvib.roads"}
            code_base = "import seatvib.workflow.registry"
            fns = {}
            for rule, code in code_new.items():
                fns[f"new {rule}"] = (lambda c=code: subprocess.run([sys.executable, "-c", c], env=sides["new"].env,
                                                                    check=True))
            if "base" in sides:
                fns["base (any rule)"] = lambda: subprocess.run([sys.executable, "-c", code_base], env=sides["base"].env,
                                                                check=True)
            runs = max(3, args.runs)
            t = interleaved({k: ((lambda i: None), (lambda _s, f=f: f())) for k, f in fns.items()}, runs,
                            max(1, args.warmup))
            lines += ["## Job start-up (a fresh `python` importing its step through the registry)", "",
                      f"Median (min–max) of {runs} interleaved runs after {max(1, args.warmup)} warm-up. "
                      "The base registry imports every step module (scipy, pandas, the comfort and vehicle "
                      "numerics) in every job; the new one only the rule's own step module. Besides this a "
                      "Snakemake `script:` job pays Snakemake's own start (unpickling the job, ~0.3 s).", "",
                      "| job | import time (s) | vs base |", "|---|---:|---:|"]
            b = t.get("base (any rule)")
            for k, v in t.items():
                lines.append(f"| {k} | {v.cell('s')} | {ratio_cell(b, v) if b is not None and k != 'base (any rule)' else ''} |")
            lines.append("")

        # ------------------------------------------------------------------ 2. clean rebuild
        clean: dict[str, Timing] = {}
        reused = {"new": args.finished_new, "base": args.finished_base}
        if any(reused.values()):
            for n, s in sides.items():
                if reused.get(n) is None:
                    raise SystemExit(f"--finished-{n}: give a finished build for every side (or --no-base)")
                s.finished = tmp / f"{n}_clean"
                shutil.copytree(reused[n], s.finished, symlinks=True)
                # this side's code and config over the finished build's (its outputs stay; unchanged
                # params and rule code: nothing reruns)
                shutil.copytree(s.template, s.finished, symlinks=True, dirs_exist_ok=True)
                clean[n] = Timing([float("nan")], 0, {"jobs": 0, "job_s": job_seconds(s.finished),
                                                      "bytes": du_bytes(s.finished / "results")})
            lines += ["## Finished builds", "", "The clean rebuilds were not timed here: the add and sweep parts start "
                      "from copies of finished builds given with --finished-new / --finished-base "
                      f"({', '.join(str(v) for v in reused.values() if v)}).", ""]
        elif {"clean", "add", "sweep"} & set(args.parts):
            def clean_setup(side):
                def setup(k):
                    return side.fresh(tmp / f"{side.name}_clean")
                return setup

            def clean_run(side):
                def run(root):
                    text = snakemake(root, side.use(root), f"-c{cores}", *side.targets, *quiet)
                    side.finished = root
                    return {"jobs": jobs_done(text), "job_s": job_seconds(root), "bytes": du_bytes(root / "results")}
                return run

            clean = interleaved({n: (clean_setup(s), clean_run(s)) for n, s in sides.items()}, args.runs, 0)
            lines += [f"## `snakemake -c{cores}` from clean", "",
                      f"Wall time, median (min–max) of {args.runs} run(s) per side, no warm-up (a warm-up would be "
                      "another clean rebuild); numba compiles its kernels once per side (empty cache in a fresh copy). "
                      + ("Targets: " + " ".join(SMOKE_TARGETS) if smoke else "Default target (everything)."), "",
                      "| side | wall (s) | jobs | results/ size (MB) |", "|---|---:|---:|---:|"]
            for n, v in clean.items():
                lines.append(f"| {n} | {v.cell('s')} | {v.result['jobs']} | {v.result['bytes'] / 1e6:.1f} |")
            if "base" in clean:
                lines += ["", f"Ratio base / new (medians): {ratio_cell(clean['base'], clean['new'])}."]
                heads.append(headline(
                    f"clean rebuild, `snakemake -c{cores}` " + ("(smoke: reduced config and targets)" if smoke else
                                                                "(default target: everything)"),
                    f"{clean['new'].text()}, {clean['new'].result['jobs']} jobs (ride chunks)",
                    f"base (`git archive {base_rev[:10]}`): {clean['base'].text()}, "
                    f"{clean['base'].result['jobs']} jobs", (clean["base"], clean["new"])))
        if clean:
            fams = sorted({f for v in clean.values() for f in v.result["job_s"]})
            lines += ["Job time of the clean build by rule family (sum of `results/benchmarks/*.tsv` `s`; only rules "
                      "with a `benchmark:` - the heavy ones - have one):", "",
                      "| rule family | " + " | ".join(f"{n} (s)" for n in clean) + " |",
                      "|---|" + "---:|" * len(clean)]
            for f in fams:
                lines.append(f"| {f} | " + " | ".join(f"{v.result['job_s'].get(f, 0):.1f}" for v in clean.values()) + " |")
            lines.append("")
            for s in sides.values():  # the sweeps start from the finished build, before any scenario is added
                s.pristine = tmp / f"{s.name}_pristine"
                shutil.copytree(s.finished, s.pristine, symlinks=True)

        # ------------------------------------------------------------------ 3. one more scenario
        if "add" in args.parts and clean:
            def add_setup(side):
                def setup(k):
                    root = side.finished
                    p = root / "config" / "config.yaml"
                    cfg = yaml.safe_load(p.read_text())
                    cfg["scenarios"].append({"name": f"E40r{k}", "road_class": "E", "speed_kmh": 40,
                                             "duration_s": 12 if smoke else 60, "seed": 700 + k,
                                             "coherence": "coherent"})
                    p.write_text(yaml.safe_dump(cfg, sort_keys=False))
                    return root
                return setup

            def add_run(side):
                def run(root):
                    return jobs_done(snakemake(root, side.use(root), f"-c{cores}", *side.targets,
                                               *new_targets(root, side), *quiet))
                return run

            add_runs = 1 if smoke else max(1, args.add_runs or args.runs)
            add = interleaved({n: (add_setup(s), add_run(s)) for n, s in sides.items()}, add_runs, args.warmup)
            lines += ["## One more scenario, then `snakemake -c2`", "",
                      f"A new 60 s ride (class E, 40 km/h) appended to the config of the finished build; median "
                      f"(min–max) of {add_runs} run(s) after {args.warmup} warm-up, each adding another "
                      "scenario. Includes Snakemake's DAG build and the report pages.", "",
                      "| side | wall (s) | jobs run |", "|---|---:|---:|"]
            for n, v in add.items():
                lines.append(f"| {n} | {v.cell('s')} | {v.result} |")
            if "base" in add:
                lines += ["", f"Ratio base / new (medians): {ratio_cell(add['base'], add['new'])}."]
                heads.append(headline(
                    f"one more {12 if smoke else 60} s scenario on a finished build, `snakemake -c{cores}`",
                    f"{add['new'].text()}, {add['new'].result} jobs",
                    f"base (`{base_rev[:10]}`): {add['base'].text()}, {add['base'].result} jobs",
                    (add["base"], add["new"])))
            lines.append("")

        # ------------------------------------------------------------------ 4. sweeps
        sweep_res: dict[tuple[str, int], Timing] = {}
        if "sweep" in args.parts and clean:
            sweep_sides = {"new": (sides["new"], False, True), "new+figures": (sides["new"], True, True)}
            if "base" in sides:
                sweep_sides["base"] = (sides["base"], True, False)
            for n in sorted(set(args.sizes) | set(base_sizes)):
                these = {k: v for k, v in sweep_sides.items() if k == "new" and n in args.sizes
                         or k != "new" and n in base_sizes}

                def sw_setup(label, side, figures, new_code, n=n):
                    def setup(k):
                        dest = tmp / f"sweep_{label.replace('+', '_')}_{n}"
                        if dest.exists():
                            shutil.rmtree(dest)
                        shutil.copytree(side.pristine, dest, symlinks=True)
                        env = side.use(dest)
                        cfg = write_sweep(dest, env, n, smoke, figures, new_code)
                        return dest, env, cfg, du_bytes(dest / "results")
                    return setup

                def sw_run(side):
                    def run(state):
                        dest, env, cfg, before = state
                        text = snakemake(dest, env, f"-c{cores}", *side.targets, *new_targets(dest, side, cfg),
                                         "--configfile", cfg.name, *quiet)
                        return {"jobs": jobs_done(text), "bytes": du_bytes(dest / "results") - before, "root": dest,
                                "cfg": cfg}
                    return run

                t = interleaved({k: (sw_setup(k, *v), sw_run(v[0])) for k, v in these.items()}, args.runs, 0)
                for k, v in t.items():
                    sweep_res[(k, n)] = v
                    print(f"sweep {n} {k}: {v.text()} ({v.result['jobs']} jobs)", file=sys.stderr)
                for v in t.values():  # free the disk
                    shutil.rmtree(v.result["root"], ignore_errors=True)
            both = [n for n in sorted(base_sizes) if ("base", n) in sweep_res and ("new+figures", n) in sweep_res]
            if both:
                n = both[-1]
                nf, b = sweep_res[("new+figures", n)], sweep_res[("base", n)]
                plain = sweep_res.get(("new", n))
                heads.append(headline(
                    f"a {n}-ride sweep on the finished default build, `snakemake -c{cores}`",
                    f"{nf.text()} with the per-scenario figures (like the base)"
                    + (f"; {plain.text()} without them" if plain is not None else ""),
                    f"base (`{base_rev[:10]}`, figures always): {b.text()}", (b, nf)))
            lines += ["## Sweeps on top of the finished default build", "",
                      f"`seatvib sweep {' '.join(sweep_args(max(args.sizes), smoke))}` and smaller (N rides: class C-G at "
                      f"20 and 50 km/h x N/10 seeds, 60 s), then `snakemake -c{cores} --configfile sweep_N.yaml` on a copy of the finished "
                      f"default build (so the time is the sweep's own: DAG build, its ride jobs, nothing of the "
                      f"default build reruns). {args.runs} run(s) per point, no warm-up. *new*: the generator's default "
                      "(no per-scenario figures; 25 rides per chunk job); *new+figures*: `--figures`; *base*: the "
                      "code before the chunks (four jobs per ride, figures always).", "",
                      "| rides | side | wall (s) | jobs | per ride (s) | disk per ride (MB) | base / side |",
                      "|---:|---|---:|---:|---:|---:|---:|"]
            for (k, n), v in sorted(sweep_res.items(), key=lambda x: (x[0][1], x[0][0])):
                b = sweep_res.get(("base", n))
                lines.append(f"| {n} | {k} | {v.cell('s')} | {v.result['jobs']} | {v.median / n:.3f} | "
                             f"{v.result['bytes'] / n / 1e6:.2f} | {ratio_cell(b, v) if b is not None and k != 'base' else ''} |")
            for k in ("new", "new+figures", "base"):
                pts = sorted((n, v) for (kk, n), v in sweep_res.items() if kk == k)
                if len(pts) >= 2:
                    (n0, t0), (n1, t1) = pts[0], pts[-1]
                    marg = (t1.median - t0.median) / (n1 - n0)
                    lines.append("")
                    lines.append(f"*{k}*: per ride {t0.median / n0:.3f} s at {n0} rides, {t1.median / n1:.3f} s at {n1}; "
                                 f"marginal cost {marg:.3f} s per ride from {n0} to {n1} (the difference is the fixed "
                                 f"cost: DAG build, start-up, the last job's tail).")
                    if len(pts) >= 3:
                        margs = [(pts[i + 1][1].median - pts[i][1].median) / (pts[i + 1][0] - pts[i][0])
                                 for i in range(len(pts) - 1)]
                        lines.append("Marginal cost per ride between successive sizes: "
                                     + ", ".join(f"{pts[i][0]}→{pts[i + 1][0]}: {m:.3f} s" for i, m in enumerate(margs)) + ".")
            lines.append("")

        # ------------------------------------------------------------------ 5. SLURM dry run
        if "slurm" in args.parts:
            import importlib.util

            if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
                notes.append("SLURM dry run skipped: snakemake-executor-plugin-slurm is not installed "
                             "(`pip install -e \".[cluster]\"`).")
            else:
                n = max(args.sizes)
                rows = []
                roots = [("from clean", sides["new"].fresh(tmp / "slurm_clean"))]
                if sides["new"].pristine is not None:
                    dest = tmp / "slurm_finished"
                    shutil.copytree(sides["new"].pristine, dest, symlinks=True)
                    roots.append(("on the finished default build", dest))
                for label, root in roots:
                    cfg = write_sweep(root, sides["new"].use(root), n, smoke, False, True)
                    text = snakemake(root, sides["new"].use(root), "-n", *sides["new"].targets,
                                     *new_targets(root, sides["new"], cfg), "--workflow-profile", "profiles/slurm",
                                     "--configfile", cfg.name)
                    rows.append((label, *count_cluster_jobs(text)))
                    shutil.rmtree(root, ignore_errors=True)
                lines += [f"## {n}-ride sweep dry-run through `profiles/slurm` (job groups)", "",
                          "`snakemake -n --workflow-profile profiles/slurm --configfile sweep.yaml`: the ride chunks "
                          "and what-ifs are `group: rides`, `group-components: rides=10` packs ten of them into one "
                          "cluster job.", "",
                          "| state | cluster jobs submitted | group jobs | chunk jobs inside groups | other jobs |",
                          "|---|---:|---:|---:|---:|"]
                for label, g, inside, alone in rows:
                    lines.append(f"| {label} | {g + alone} | {g} | {inside} | {alone} |")
                lines.append("")

        # ------------------------------------------------------------------ 6. per ride, in process
        if "perride" in args.parts:
            lines += perride_section(args, smoke)
    finally:
        if args.keep is None:
            shutil.rmtree(tmp, ignore_errors=True)
    lines += ["", f"Machine: {load_note(args.load_start)}."] + ([""] + notes if notes else [])
    if heads:
        lines += ["", "\n\n".join(heads)]
    write_result("bench_rebuild", "\n".join(lines) + "\n", args)
    return 0


def perride_section(args, smoke: bool) -> list[str]:
    """Cost of one ride of a chunk (in process, new code) against duration and output rate."""
    sys.path.insert(0, str(REPO / "src"))
    from seatvib.workflow.parse import SCENARIO_FILES, METRIC_KEYS, chunk_files
    from seatvib.workflow.steps import ride as steps

    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    body = {"model": str(REPO / "resources/models/paper_6dof.yaml"), "refit": "unused"}
    veh = str(REPO / cfg["vehicle"]["file"])
    metrics = {k: cfg["comfort"][k] for k in METRIC_KEYS}
    cases = [(12.0, 200.0)] if smoke else [(30.0, 200.0), (60.0, 200.0), (120.0, 200.0), (60.0, 500.0), (60.0, 1000.0)]
    n_rides = 1 if smoke else 3
    work = Path(tempfile.mkdtemp(prefix="seatvib-bench-perride-"))
    cwd = os.getcwd()
    rows = []
    try:
        os.chdir(work)
        for dur, fs in cases:
            for figures in (False, True):
                scen = [{"name": f"C70_{i}", "road_class": "C", "speed_kmh": 70, "duration_s": dur, "seed": 10 + i,
                         **({} if figures else {"figures": False})} for i in range(n_rides)]
                pc = {**cfg["passenger"], "body": "published"}
                params = {"scenarios": scen, "roads": cfg["roads"], "vehicle": {**cfg["vehicle"], "fs_out_hz": fs},
                          "body": "published", "settle_s": pc["settle_s"], "metrics": metrics, "passenger": pc}
                names = [s["name"] for s in scen]
                outs = chunk_files(names, SCENARIO_FILES, figures=names if figures else [])

                def run():
                    return steps.ride_chunk({"vehicle": veh, **body, "measured": []}, outs, params)

                reps = 1 if smoke else max(1, args.runs)
                t = interleaved({"x": ((lambda k: None), (lambda _s: run()))}, reps, 0 if smoke else 1)["x"]
                size = sum(Path(p).stat().st_size for v in outs.values() for p in v) / n_rides
                rows.append((dur, fs, figures, t, size))
    finally:
        os.chdir(cwd)
        shutil.rmtree(work, ignore_errors=True)
    out = ["## One ride of a chunk, in process (cost per ride against duration and output rate)", "",
           f"`ride_chunk` of {n_rides} rides (class C, 70 km/h; published body, coupled occupant, nonlinear): road, "
           "ride (ETD2 1 ms, compiled), seat record, passenger tables, comfort table, with and without the three "
           "figures; per ride = median / rides, after one warm-up chunk. Files: the ride's outputs on disk.", "",
           "| duration (s) | fs_out (Hz) | figures | per ride (s) | files per ride (MB) |", "|---:|---:|---|---:|---:|"]
    for dur, fs, fig, t, size in rows:
        out.append(f"| {dur:g} | {fs:g} | {'yes' if fig else 'no'} | {t.median / n_rides:.3f} "
                   f"({t.min / n_rides:.3f}–{t.max / n_rides:.3f}) | {size / 1e6:.2f} |")
    return out + [""] + study_estimate(rows, n_rides)


def study_estimate(rows, n_rides: int, n_scenarios: int = 100_000, job_startup_s: float = 3.0) -> list[str]:
    """What an ``n_scenarios`` sweep of 60 s rides at 200 Hz (no per-scenario figures) needs on SLURM,
    from the measured per-ride cost and files of :func:`perride_section`, the sweep's rides per chunk
    (``seatvib.workflow.sweep.RIDES_PER_CHUNK``) and the SLURM profile's job groups
    (``profiles/slurm/config.yaml``, ``group-components``). ``job_startup_s``: a chunk job's Python and
    Snakemake start (the ``startup`` part measures the import; ~0.3 s of Snakemake's own, rounded up)."""
    import math

    from seatvib.workflow.sweep import RIDES_PER_CHUNK

    ref = [(t, size) for dur, fs, fig, t, size in rows if dur == 60.0 and fs == 200.0 and not fig]
    if not ref:
        return []
    t, size = ref[0]
    prof = yaml.safe_load((REPO / "profiles" / "slurm" / "config.yaml").read_text())
    group = dict(str(g).split("=") for g in prof.get("group-components", [])).get("rides", "1")
    per_ride = t.median / n_rides
    chunks = math.ceil(n_scenarios / RIDES_PER_CHUNK)
    cluster_jobs = math.ceil(chunks / int(group))
    core_h = (n_scenarios * per_ride + chunks * job_startup_s) / 3600
    chunk_min = RIDES_PER_CHUNK * per_ride / 60
    storage_gb = n_scenarios * size / 1e9
    hl = headline(f"a {n_scenarios:,}-scenario sweep on SLURM (60 s rides at 200 Hz, estimated from the measured ride)",
                  f"{cluster_jobs:,} cluster jobs ({chunks:,} ride chunks of {RIDES_PER_CHUNK}, {group} per job group), "
                  f"{core_h:.0f} core-hours, {storage_gb:.0f} GB of records",
                  f"one ride in process: {per_ride:.3f} s, {size / 1e6:.2f} MB",
                  f"{1000 * per_ride / 3600:.2f} core-hours per 1000 rides; cost linear in the number of scenarios")
    return ["## A 100 000-scenario study on SLURM (estimate)", "",
            f"From the 60 s / 200 Hz row above (no per-scenario figures, as `seatvib sweep` writes them): "
            f"{n_scenarios:,} rides × {per_ride:.3f} s = {n_scenarios * per_ride / 3600:.0f} core-hours of rides, "
            f"plus {chunks:,} chunk jobs ({RIDES_PER_CHUNK} rides each, `seatvib sweep`'s default) × "
            f"{job_startup_s:g} s start-up = {chunks * job_startup_s / 3600:.1f} core-hours: **{core_h:.0f} core-hours**. "
            f"The profile's job groups (`group-components: rides={group}`) submit them as **{cluster_jobs:,} cluster "
            f"jobs** (plus the few aggregate jobs: the sweep table, the report), each chunk about {chunk_min:.1f} min "
            f"on one core; at the profile's `jobs: {prof.get('jobs')}` at once, about "
            f"{math.ceil(cluster_jobs / int(prof.get('jobs', 1))) * chunk_min:.0f} min of wall time in "
            f"{math.ceil(cluster_jobs / int(prof.get('jobs', 1)))} waves if the cluster grants them (each cluster job asks "
            f"for {group} CPUs). Storage: {size / 1e6:.2f} MB of records and tables per ride, "
            f"**{storage_gb:.0f} GB** (`results/sims/`, `results/roads/`; delete them after the tables are made, "
            f"or lower `vehicle.fs_out_hz`: the records grow with duration × output rate). Not measured here: "
            f"Snakemake's DAG of {n_scenarios:,} scenarios on the login node (measured up to 1000 "
            f"in `bench_dag.md`; each chunk job declares every file of its rides).", "", hl, ""]


if __name__ == "__main__":
    raise SystemExit(main())
