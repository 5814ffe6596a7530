#!/usr/bin/env python3
"""Mutation testing of the numerics modules with mutmut 3 (``pip install -e ".[mutation]"``).

    python tools/mutation_test.py spectra audit          # run, then report each module's score
    python tools/mutation_test.py vehicle --sample 400   # a seeded random sample of 400 mutants
    python tools/mutation_test.py roads --report-only    # the score of the last run, no testing
    python tools/mutation_test.py comfort --survivors    # also print the diff of every live survivor

Each module is mutated alone and checked against the test files that exercise it (``TESTS`` below;
the workflow, report, study and CLI tests are left out: they are slow and test the glue). Work happens
in a scratch copy, ``build/mutation/<module>/`` (git-ignored): the checkout's ``src/``, ``tests/``,
``resources/``, ``config/``, ``workflow/schemas/``, ``results/tables/`` and ``pyproject.toml`` with a ``[tool.mutmut]`` section added.
mutmut runs there with one worker (``--max-children 1``: the tests share the machine); its results are
kept, so a second run re-tests only mutants whose function or tests changed.

Functions that numba compiles at run time (``NUMBA_JITTED``) are not mutated: mutmut's trampoline
cannot be compiled. mutmut itself skips decorated functions, so ``_frf_kernel`` (one ``@njit``
function) has no mutants.

The score of a module is ``killed / (total - equivalent)``, where ``killed`` counts mutants a test
detected (failed, timed out or crashed) and ``equivalent`` the survivors listed in
``tests/mutation_equivalents.yaml`` (one entry per surviving mutant: module, function, the changed
lines, the reason no test can tell it from the original). A listed mutant is matched by its function
and its changed lines, not by mutmut's number (which shifts when the function is edited); entries that
match no survivor any more are reported as stale. Exit status 1 if a module is below ``--target``
(default 0.85) or has stale entries, 2 on a usage or mutmut error.

Two traps when writing tests that kill mutants: mutmut runs a mutant only against the tests that called
the mutated function themselves in its coverage run, so a check inside a test that reuses a module- or
session-scoped fixture (computed during another test) does not count for that function; and values memoised
with ``functools.lru_cache`` in mutmut's parent process (comfort's IIR designs and FFT weights) are
inherited by every mutant's forked test run, so such functions are tested from a cleared cache.

Takes roughly 1-5 min (spectra, audit, frf) to about an hour (roads, comfort, vehicle) of one core.
Not run in CI.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import random
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EQUIVALENTS = ROOT / "tests" / "mutation_equivalents.yaml"

#: module -> the unit-test files that exercise it (tests/ relative; missing files are skipped)
TESTS = {
    "spectra": ["test_spectra_mutants.py", "test_roads.py", "test_roads_classify.py", "test_passenger.py"],
    "audit": ["test_audit_io.py", "test_audit_mutants.py"],
    "frf": ["test_frf_methods.py", "test_models_frf.py", "test_properties.py", "test_passenger.py",
            "test_frf_mutants.py"],
    "_frf_kernel": ["test_frf_methods.py", "test_models_frf.py"],
    "roads": ["test_roads.py", "test_roads_classify.py", "test_properties.py", "test_roads_mutants.py"],
    "comfort": ["test_comfort.py", "test_comfort_weightings.py", "test_properties.py", "test_comfort_mutants.py"],
    "vehicle": ["test_vehicle.py", "test_vehicle_engines.py", "test_vehicle_system.py", "test_vehicle_mutants.py"],
    # test_audit_io.py: the measured-data reader (fit.read_measured, MeasuredData) is tested there
    "fit": ["test_fit.py", "test_fit_kernel.py", "test_fit_converged.py", "test_properties.py", "test_audit_io.py",
            "test_fit_mutants.py", "test_fit_mutants_b.py"],
    # test_discovery.py is left out: it exercises effects only through the evidence workflow, about 20 s
    # of tests per mutant (a full run would take hours of one core)
    "effects": ["test_effects.py", "test_effects_mutants.py"],
}

#: module -> extra pytest arguments (the converged-fit runs marked slow take minutes per mutant)
PYTEST_EXTRA = {"fit": ["-m", "not slow"]}

#: module -> functions handed to numba.njit at run time (kept unmutated: see the module docstring)
NUMBA_JITTED = {"vehicle": ["_etd2_loop", "_fir_decimate_loop"]}

#: mutmut's statuses (``mutmut results``) that count as detected / undetected
DETECTED = ("killed", "timeout", "segfault")
UNDETECTED = ("survived", "no tests")


def _copytree(src: Path, dst: Path) -> None:
    """Mirror ``src`` into ``dst`` (symbolic links followed), keeping unchanged files' mtimes."""
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis"))


def _mark_jitted(path: Path, names: list[str]) -> None:
    """Append ``# pragma: no mutate block`` to the header line of each function in ``names``."""
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines(keepends=True)
    found = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.FunctionDef) and node.name in names:
            first_body = node.body[0].lineno - 1  # 0-based index of the first body line
            i = first_body - 1
            while not lines[i].rstrip().endswith(":"):
                i -= 1
            lines[i] = lines[i].rstrip("\n").rstrip() + "  # pragma: no mutate block\n"
            found.add(node.name)
    missing = set(names) - found
    if missing:
        raise SystemExit(f"mutation_test: {path}: no function {sorted(missing)} (update NUMBA_JITTED)")
    path.write_text("".join(lines), encoding="utf-8")


def prepare(module: str, work: Path, tests: list[str]) -> None:
    """Scratch project for ``module`` under ``work`` (previous mutmut results kept)."""
    work.mkdir(parents=True, exist_ok=True)
    for name in ("src", "tests", "resources", "config"):   # config: the vehicle scenarios read config.yaml
        _copytree(ROOT / name, work / name)
    _copytree(ROOT / "workflow" / "schemas", work / "workflow" / "schemas")
    # the committed tables: tests of fit's six-seed convergence read results/tables/fit_convergence.csv
    _copytree(ROOT / "results" / "tables", work / "results" / "tables")
    if module in NUMBA_JITTED:
        _mark_jitted(work / "src" / "seatvib" / f"{module}.py", NUMBA_JITTED[module])
    toml = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    lst = lambda xs: "[" + ", ".join(json.dumps(x) for x in xs) + "]"  # noqa: E731
    toml += f"""

[tool.mutmut]
source_paths = ["src"]
only_mutate = ["src/seatvib/{module}.py"]
also_copy = ["resources", "workflow", "config", "results"]
pytest_add_cli_args_test_selection = {lst(tests)}
pytest_add_cli_args = {lst(["-p", "no:cacheprovider", "-p", "no:randomly", "-q", *PYTEST_EXTRA.get(module, [])])}
use_git_change_detection = false
"""
    (work / "pyproject.toml").write_text(toml, encoding="utf-8")


def _env(work: Path) -> dict:
    # the directory must exist before Python starts, or the import system caches it as absent and
    # the tests import the checkout's seatvib instead of the mutated copy
    (work / "mutants" / "src").mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env["PYTHONPATH"] = str(work / "mutants" / "src")
    env.setdefault("NUMBA_CACHE_DIR", str(work / "numba_cache"))
    env["MPLBACKEND"] = "Agg"
    return env


def _mutmut_run(work: Path, args: list[str]) -> int:
    """``mutmut run ARGS`` in ``work``, its output to ``work/mutmut.log``; the last status line printed."""
    cmd = [sys.executable, "-m", "mutmut", "run", *args]
    log = work / "mutmut.log"
    with open(log, "w", encoding="utf-8") as fh:
        rc = subprocess.run(cmd, cwd=work, env=_env(work), text=True, stdout=fh, stderr=subprocess.STDOUT).returncode
    text = log.read_text(encoding="utf-8", errors="replace")
    tail = text.replace("\r", "\n").splitlines()
    progress = re.findall(r"\d+/\d+ +🎉[^\n\r⠁-⣿]*", text)
    rate = [ln for ln in tail if "mutations/second" in ln]
    print("   ", progress[-1].strip() if progress else "", "|", rate[-1] if rate else f"(see {log})", flush=True)
    if rc:
        print("\n".join(tail[-30:]), file=sys.stderr)
    return rc


def mutant_names(work: Path, module: str) -> list[str]:
    """Every mutant name of ``module`` (as mutmut would make them), without running anything."""
    code = ("import sys; from pathlib import Path\n"
            "from mutmut.mutation.file_mutation import mutate_file_contents\n"
            f"p = Path('src/seatvib/{module}.py')\n"
            "m = mutate_file_contents(str(p), p.read_text())\n"
            f"print('\\n'.join('seatvib.{module}.' + n for n in m.mutant_names))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=work, env=_env(work), text=True,
                         capture_output=True, check=True)
    return [n for n in out.stdout.split() if n]


def results(work: Path, module: str) -> dict[str, str]:
    """mutant name -> mutmut's status ("killed", "survived", "no tests", "timeout", ...) of the last run."""
    if not (work / "mutants").is_dir():
        return {}
    out = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"], cwd=work, env=_env(work),
                         text=True, capture_output=True, check=True).stdout
    prefix = f"seatvib.{module}."
    pairs = (ln.strip().rsplit(": ", 1) for ln in out.splitlines() if ": " in ln)
    return {name: status for name, status in pairs if name.startswith(prefix)}


def _changed_lines(diff: str) -> tuple[list[str], list[str]]:
    minus = [ln[1:].strip() for ln in diff.splitlines() if ln.startswith("-") and not ln.startswith("---")]
    plus = [ln[1:].strip() for ln in diff.splitlines() if ln.startswith("+") and not ln.startswith("+++")]
    return minus, plus


def diffs(work: Path, module: str, names: list[str]) -> dict[str, str]:
    """The unified diff of each mutant in ``names`` (what ``mutmut show`` prints), in one process."""
    if not names:
        return {}
    code = ("import json, sys\n"
            "from mutmut.mutation.diff_apply import get_diff_for_mutant\n"
            "names = json.load(sys.stdin)\n"
            f"path = 'src/seatvib/{module}.py'\n"
            "print(json.dumps({n: get_diff_for_mutant(n, path=path) for n in names}))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=work, env=_env(work), text=True,
                         input=json.dumps(names), capture_output=True, check=True)
    return json.loads(out.stdout)


def function_of(name: str) -> str:
    """``seatvib.roads.xǁRoadǁ__init____mutmut_3`` -> ``Road.__init__``; ``x_iri__mutmut_2`` -> ``iri``."""
    key = name.rsplit(".", 1)[1].rsplit("__mutmut_", 1)[0]
    if key.startswith("xǁ"):
        return ".".join(key[2:].split("ǁ"))
    return key[2:] if key.startswith("x_") else key


def load_equivalents() -> list[dict]:
    import yaml

    if not EQUIVALENTS.is_file():
        return []
    data = yaml.safe_load(EQUIVALENTS.read_text(encoding="utf-8")) or {}
    entries = data.get("equivalents", [])
    for i, e in enumerate(entries):
        for key in ("module", "function", "original", "mutated", "reason"):
            if key not in e:
                raise SystemExit(f"{EQUIVALENTS}: equivalents[{i}]: key {key!r} missing")
    return entries


def _norm(lines) -> list[str]:
    if isinstance(lines, str):
        lines = lines.splitlines()
    return [" ".join(ln.split()) for ln in lines if ln.strip()]


def score(work: Path, module: str, equivalents: list[dict], sample: set[str] | None,
          print_survivors: bool) -> dict:
    codes = results(work, module)
    if sample is not None:
        codes = {k: v for k, v in codes.items() if k in sample}
    outcome: dict[str, int] = {}
    survivors = []
    for name, status in codes.items():
        outcome[status] = outcome.get(status, 0) + 1
        if status in UNDETECTED:
            survivors.append(name)
    mine = [e for e in equivalents if e["module"] == module]
    used = set()
    live, equivalent = [], []
    diff_by_name = diffs(work, module, sorted(survivors))
    for name in sorted(survivors):
        diff = diff_by_name[name]
        minus, plus = _changed_lines(diff)
        match = next((i for i, e in enumerate(mine) if i not in used and e["function"] == function_of(name)
                      and _norm(e["original"]) == _norm(minus) and _norm(e["mutated"]) == _norm(plus)), None)
        if match is None:
            live.append((name, diff))
        else:
            used.add(match)
            equivalent.append(name)
    stale = [e for i, e in enumerate(mine) if i not in used]
    detected = sum(v for k, v in outcome.items() if k in DETECTED)
    total = len(codes)
    denom = total - len(equivalent)
    res = {"module": module, "total": total, "detected": detected, "equivalent": len(equivalent),
           "live_survivors": len(live), "outcome": outcome,
           "score": detected / denom if denom else float("nan"),
           "raw_score": detected / total if total else float("nan"),
           "stale": stale if sample is None else [], "live": live}
    if print_survivors:
        for name, diff in live:
            print(f"\n### {name}  ({function_of(name)})\n{diff}")
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("modules", nargs="+", metavar="MODULE", help=f"one or more of {', '.join(TESTS)}")
    ap.add_argument("--sample", type=int, metavar="N", help="test a seeded random sample of N mutants")
    ap.add_argument("--seed", type=int, default=1, help="seed of the sample (default 1)")
    ap.add_argument("--max-children", type=int, default=1, help="mutmut workers (default 1)")
    ap.add_argument("--report-only", action="store_true", help="no testing: report the last run's results")
    ap.add_argument("--survivors", action="store_true", help="print the diff of every survivor not listed "
                    "as equivalent")
    ap.add_argument("--stub", action="store_true", help="print an equivalents-list entry (reason to be "
                    "written) for every survivor not listed yet")
    ap.add_argument("--target", type=float, default=0.85, help="score each module must reach (default 0.85)")
    ap.add_argument("--workdir", type=Path, default=ROOT / "build" / "mutation",
                    help="scratch directory (default build/mutation)")
    args = ap.parse_args(argv)
    unknown = [m for m in args.modules if m not in TESTS]
    if unknown:
        ap.error(f"unknown module(s) {unknown}: expected one of {', '.join(TESTS)}")
    if shutil.which("mutmut") is None and subprocess.run([sys.executable, "-c", "import mutmut"]).returncode:
        ap.error('mutmut is not installed: pip install -e ".[mutation]"')
    equivalents = load_equivalents()
    known = {e["module"] for e in equivalents} - set(TESTS)
    if known:
        raise SystemExit(f"{EQUIVALENTS}: unknown module(s) {sorted(known)}")

    rows = []
    for module in args.modules:
        work = args.workdir / module
        tests = [f"tests/{t}" for t in TESTS[module] if (ROOT / "tests" / t).is_file()]
        sample = None
        if not args.report_only:
            prepare(module, work, tests)
            names: list[str] = []
            if args.sample:
                every = mutant_names(work, module)
                sample = set(random.Random(args.seed).sample(every, min(args.sample, len(every))))
                names = sorted(sample)
            print(f"== {module}: mutmut run --max-children {args.max_children} against {' '.join(tests)}"
                  + (f" (sample of {len(names)} mutants, seed {args.seed})" if names else ""), flush=True)
            rc = _mutmut_run(work, ["--max-children", str(args.max_children), *names])
            if rc:
                print(f"mutation_test: mutmut run failed for {module} (exit {rc})", file=sys.stderr)
                return 2
        elif args.sample:
            every = mutant_names(work, module)
            sample = set(random.Random(args.seed).sample(every, min(args.sample, len(every))))
        rows.append(score(work, module, equivalents, sample, args.survivors))

    if args.stub:
        import yaml

        stub = []
        for r in rows:
            for name, diff in r["live"]:
                minus, plus = _changed_lines(diff)
                stub.append({"module": r["module"], "function": function_of(name), "mutant": name,
                             "original": minus[0] if len(minus) == 1 else minus,
                             "mutated": plus[0] if len(plus) == 1 else plus, "reason": "TODO"})
        print(yaml.safe_dump(stub, sort_keys=False, allow_unicode=True, width=200))

    print("\n| module | mutants | detected | equivalent | live survivors | score | outcomes |")
    print("|---|---|---|---|---|---|---|")
    bad = False
    for r in rows:
        oc = ", ".join(f"{k} {v}" for k, v in sorted(r["outcome"].items()))
        print(f"| {r['module']} | {r['total']} | {r['detected']} | {r['equivalent']} | {r['live_survivors']} "
              f"| {r['score']:.1%} | {oc} |")
        if not r["total"] or r["score"] < args.target:
            bad = True
        for e in r["stale"]:
            bad = True
            print(f"stale entry in {EQUIVALENTS.name}: {r['module']}.{e['function']}: "
                  f"{' / '.join(_norm(e['mutated']))}", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
