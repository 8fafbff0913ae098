"""The import rules and size limits of docs/architecture.md, read from the sources.

Every ``import`` / ``from ... import`` statement of every module under krit_cli/ (including
imports inside functions) is resolved to an absolute module name and checked against the
rules of the "Import rules" section. The size rule: no module under krit_cli/numerics over
800 lines (exceptions listed with their reason in SIZE_EXCEPTIONS).
"""

import ast
import sys
from pathlib import Path

import pytest

import krit_cli

PKG = Path(krit_cli.__file__).resolve().parent
STDLIB = set(sys.stdlib_module_names) | {"__future__"}
NUMERIC_LIBS = {"numpy", "scipy", "numba"}
SUBPACKAGES = ("core", "equilibria", "curves", "orbits", "trajectories", "basins", "recovery", "scheduling")
MAX_MODULE_LINES = 800
# module path (relative to krit_cli/) -> why it may exceed MAX_MODULE_LINES
SIZE_EXCEPTIONS: dict[str, str] = {}


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path):
    """(line, absolute module name) for every import in ``path``; ``from . import x`` gives
    both the package and ``package.x`` (x may be a submodule)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            yield node.lineno, mod
            for alias in node.names:
                yield node.lineno, f"{mod}.{alias.name}"


def _modules(under=""):
    return sorted((PKG / under).rglob("*.py"))


def _is(mod, prefix):
    return mod == prefix or mod.startswith(prefix + ".")


def _own(mod):
    """Import names that are krit modules (drop ``from pkg import name`` of non-modules)."""
    if not _is(mod, "krit_cli"):
        return False
    parts = mod.split(".")
    p = PKG.parent.joinpath(*parts)
    return p.with_suffix(".py").exists() or (p / "__init__.py").exists()


def _violations(under, rule):
    bad = []
    for path in _modules(under):
        for line, mod in _imports(path):
            msg = rule(_module_name(path), mod)
            if msg:
                bad.append(f"{path.relative_to(PKG.parent)}:{line}: imports {mod}: {msg}")
    return sorted(set(bad))


def test_resolver_sees_relative_and_nested_imports():
    path = PKG / "numerics" / "equilibria" / "kernel.py"
    mods = {m for _, m in _imports(path)}
    assert "krit_cli.numerics.core.linalg" in mods
    assert "numpy" in mods


def test_numerics_imports_only_numeric_libraries_stdlib_and_numerics():
    def rule(me, mod):
        top = mod.split(".")[0]
        if top in NUMERIC_LIBS or top in STDLIB:
            return None
        if _is(mod, "krit_cli.numerics"):
            return None
        return "numerics may import only numpy/scipy/numba, the standard library and numerics"
    assert _violations("numerics", rule) == []


def test_numerics_core_imports_no_other_numerics_subpackage():
    others = [f"krit_cli.numerics.{s}" for s in SUBPACKAGES if s != "core"]

    def rule(me, mod):
        if any(_is(mod, o) for o in others):
            return "numerics/core is the foundation and imports no other capability"
        return None
    assert _violations("numerics/core", rule) == []


def test_runners_never_import_reports_or_cli():
    def rule(me, mod):
        if _is(mod, "krit_cli.reports") or _is(mod, "krit_cli.cli"):
            return "runners return results; reports and the CLI come after them"
        return None
    assert _violations("runners", rule) == []


def test_reports_do_not_import_runners():
    def rule(me, mod):
        if _is(mod, "krit_cli.runners"):
            return "reports consume results, they do not run studies"
        return None
    assert _violations("reports", rule) == []


def test_nothing_imports_cli():
    def rule(me, mod):
        if me != "krit_cli.cli" and not _is(me, "krit_cli.cli") and _is(mod, "krit_cli.cli"):
            return "nothing imports the CLI"
        return None
    assert _violations("", rule) == []


def test_models_import_only_numerics_core_of_the_numerics():
    def rule(me, mod):
        if _is(mod, "krit_cli.numerics") and _own(mod) and not (
            mod == "krit_cli.numerics" or _is(mod, "krit_cli.numerics.core")
        ):
            return "models use the foundations (signatures, derivatives), not the solvers"
        if _is(mod, "krit_cli.runners") or _is(mod, "krit_cli.reports"):
            return "models are below runners and reports"
        return None
    assert _violations("models", rule) == []


@pytest.mark.parametrize("path", _modules("numerics"), ids=lambda p: str(p.relative_to(PKG)))
def test_numerics_module_size(path):
    rel = path.relative_to(PKG).as_posix()
    n = len(path.read_text(encoding="utf-8").splitlines())
    if rel in SIZE_EXCEPTIONS:
        pytest.skip(f"{rel}: {n} lines, allowed: {SIZE_EXCEPTIONS[rel]}")
    assert n <= MAX_MODULE_LINES, f"{rel} has {n} lines (limit {MAX_MODULE_LINES})"


MAX_FUNCTION_LINES = 150
# "module path::function" -> why it may exceed MAX_FUNCTION_LINES
FUNCTION_EXCEPTIONS: dict[str, str] = {}


def test_numerics_function_size():
    """No function under krit_cli/numerics over 150 lines (decorators excluded, docstring included)."""
    too_long = []
    for path in _modules("numerics"):
        rel = path.relative_to(PKG).as_posix()
        if rel in SIZE_EXCEPTIONS:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                key = f"{rel}::{node.name}"
                if n > MAX_FUNCTION_LINES and key not in FUNCTION_EXCEPTIONS:
                    too_long.append(f"{key}: {n} lines")
    assert too_long == []


def test_execution_imports_only_numerics_models_and_the_cluster_libraries():
    """krit_cli/execution (backends) sits beside the runners: numerics, models, numpy/numba,
    the standard library and dask/distributed; never schema, runners, reports or the CLI."""
    def rule(me, mod):
        top = mod.split(".")[0]
        if top in NUMERIC_LIBS or top in STDLIB or top in ("dask", "distributed"):
            return None
        if _is(mod, "krit_cli.numerics") or _is(mod, "krit_cli.models") or _is(mod, "krit_cli.execution"):
            return None
        return "execution may import numerics, models, dask/distributed and the standard library"
    assert _violations("execution", rule) == []
