"""The numba disk cache never serves machine code compiled from older numerics sources.

numba stamps a cache entry with the source of the function's own file only; a cached caller
(``newton_entry`` in numerics/core/newton.py) holds the machine code of the helpers it inlined
(``inf_norm`` in numerics/core/linalg.py). krit stamps its entries with a hash of every source
under krit_cli/numerics and krit_cli/models as well (numerics/core/jitcache.py), so an edited
helper recompiles its callers. The test runs three fresh processes on a temporary copy of the
package: compile, load from the cache, and after an edit of the helper recompile.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import krit_cli

PKG = Path(krit_cli.__file__).resolve().parent

SCRIPT = r"""
import numpy as np
from numba import cfunc
from krit_cli.numerics.core.signatures import RHS_SIG
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.core.newton import newton_entry
import krit_cli

@cfunc(RHS_SIG)
def rhs(x, p, out):
    out[0] = x[0] * x[0] - p[0]

x = np.array([1.0])
conv, res, it = newton_entry(rhs, missing_jacobian, False, x, np.array([2.0]), 1e-12, 30)
st = newton_entry.stats
print(krit_cli.__file__)
print(int(conv), int(sum(st.cache_hits.values())), int(sum(st.cache_misses.values())))
"""


def _run(root):
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CACHE")}
    env["PYTHONPATH"] = str(root)
    out = subprocess.run([sys.executable, "-c", SCRIPT], cwd=root, env=env, capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    where, line = out.stdout.strip().splitlines()[-2:]
    assert where.startswith(str(root)), where  # the copy, not the checkout, was imported
    conv, hits, misses = map(int, line.split())
    return conv, hits, misses


def test_edited_helper_recompiles_its_cached_callers(tmp_path):
    shutil.copytree(PKG, tmp_path / "krit_cli", ignore=shutil.ignore_patterns("__pycache__"))
    conv, hits, misses = _run(tmp_path)
    assert (conv, hits, misses) == (1, 0, 1)  # compiled and saved
    conv, hits, misses = _run(tmp_path)
    assert (conv, hits, misses) == (1, 1, 0)  # loaded from the disk cache
    # edit the helper only: ||v||_inf + 1 can never fall below the tolerance
    linalg = tmp_path / "krit_cli" / "numerics" / "core" / "linalg.py"
    src = linalg.read_text()
    assert src.count("    return m\n") >= 1
    linalg.write_text(src.replace("    return m\n", "    return m + 1.0\n", 1))
    conv, hits, misses = _run(tmp_path)
    assert (conv, hits, misses) == (0, 0, 1)  # recompiled with the edited helper


def _top_imports(path, before_line):
    """Absolute krit module names imported at module level above ``before_line``."""
    import ast

    name = ".".join(path.relative_to(PKG.parent).with_suffix("").parts)
    if path.name == "__init__.py":
        name = name.rsplit(".", 1)[0]
        package = name
    else:
        package = name.rsplit(".", 1)[0]
    out = set()
    for node in ast.parse(path.read_text()).body:
        if node.lineno >= before_line:
            break
        if isinstance(node, ast.ImportFrom):
            base = package.split(".")
            mod = node.module or ""
            if node.level:
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([mod] if mod else []))
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return {m for m in out if m.startswith("krit_cli")}


def _file_of(mod):
    p = PKG.parent.joinpath(*mod.split("."))
    if p.with_suffix(".py").exists():
        return p.with_suffix(".py")
    if (p / "__init__.py").exists():
        return p / "__init__.py"
    return None


def test_every_cached_krit_module_installs_the_tree_stamp_first():
    """Every module under krit_cli that defines a ``cache=True`` function imports (directly or
    through krit modules it imports) numerics/core/jitcache.py above its first definition, so
    numba picks the tree-stamped locator when it decorates (a static check: no compilation)."""
    target = "krit_cli.numerics.core.jitcache"
    checked = 0
    for path in sorted(PKG.rglob("*.py")):
        lines = path.read_text().splitlines()
        first = next((i + 1 for i, line in enumerate(lines) if line.lstrip().startswith("@njit") and "cache=True" in line), None)
        if first is None or path.name == "jitcache.py":
            continue
        checked += 1
        mod_name = ".".join(path.relative_to(PKG.parent).with_suffix("").parts)
        parents = [mod_name.rsplit(".", k)[0] for k in range(1, mod_name.count("."))]
        seen, todo = set(), list(_top_imports(path, first)) + parents  # parent packages run first
        while todo:
            mod = todo.pop()
            if mod in seen:
                continue
            seen.add(mod)
            f = _file_of(mod)
            if f is not None and mod != target:
                todo.extend(_top_imports(f, 10**9))
        assert target in seen, f"{path.relative_to(PKG.parent)} defines cached functions before importing jitcache"
    assert checked >= 20
