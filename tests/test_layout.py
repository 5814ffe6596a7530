"""The package's architecture, checked: no import cycle, numerics below the glue, nothing reads Snakemake.

The import graph is read from the sources with :mod:`ast` (every ``import`` statement, at module level
or inside a function: a lazy import is still a dependency), so the test needs nothing to be importable.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PKG = SRC / "seatvib"

#: the flat public numerics API
NUMERICS = ("models", "frf", "fit", "audit", "effects", "spectra", "roads", "vehicle", "passenger", "comfort",
            "io", "discovery", "_frf_kernel", "_fit_kernel", "_eig_kernel")  # compiled kernels (numba kept out of the public imports)
#: the layers, lowest first; a module may import only from its own layer or below
LAYERS = {"numerics": 0, "studies": 1, "report": 2, "workflow": 3, "cli": 4}


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _resolve(current: str, is_pkg: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = current.split(".") if is_pkg else current.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def import_graph() -> dict[str, set[str]]:
    """module -> the seatvib modules it imports (names resolved to existing modules)."""
    files = {_module_name(p): p for p in PKG.rglob("*.py")}
    graph: dict[str, set[str]] = {m: set() for m in files}
    for mod, path in files.items():
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(mod, is_pkg, node)
                targets = [f"{base}.{a.name}" for a in node.names] + [base]
            for t in targets:
                while t and t not in files:  # "seatvib.report.figures.style.close" -> the module
                    t = t.rpartition(".")[0]
                if t.startswith("seatvib") and t != mod and t != "seatvib":
                    graph[mod].add(t)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    found, state, stack = [], {}, []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                found.append(stack[stack.index(m):] + [m])
            elif m not in state:
                visit(m)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n)
    return found


def _layer(mod: str) -> int:
    parts = mod.split(".")
    if len(parts) == 1:
        return -1
    top = parts[1]
    if top in NUMERICS:
        return LAYERS["numerics"]
    return LAYERS.get(top, LAYERS["numerics"] if top == "__init__" else -1)


def test_the_import_graph_is_read():
    g = import_graph()
    assert "seatvib.fit" in g["seatvib.workflow.steps.biodynamics"]
    assert "seatvib.workflow.steps.ride" in g["seatvib.workflow.registry"]


def test_no_import_cycle():
    cycles = _cycles(import_graph())
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_every_module_has_a_layer():
    unknown = [m for m in import_graph() if m != "seatvib" and _layer(m) < 0]
    assert not unknown, f"modules outside the documented layout: {unknown}"


def test_numerics_do_not_import_the_glue():
    bad = [(m, t) for m, ts in import_graph().items() for t in ts
           if m != "seatvib" and _layer(t) > _layer(m)]
    assert not bad, "upward imports (a lower layer importing a higher one): " + ", ".join(f"{m} -> {t}" for m, t in bad)


@pytest.mark.parametrize("path", sorted(PKG.rglob("*.py")), ids=lambda p: str(p.relative_to(PKG)))
def test_nothing_in_src_reads_snakemake_globals(path):
    text = path.read_text()
    assert "__main__" not in text or "if __name__ == \"__main__\"" in text, f"{path} looks at __main__"
    assert "snakemake." not in text.replace("snakemake.utils", ""), f"{path} uses the snakemake object"
