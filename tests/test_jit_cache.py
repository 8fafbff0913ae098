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


def test_every_cached_krit_function_is_tree_stamped():
    """Each ``cache=True`` dispatcher defined under krit_cli uses a tree-stamped locator."""
    import importlib
    import pkgutil

    from numba.core.registry import CPUDispatcher

    from krit_cli.numerics.core import jitcache

    seen = 0
    for info in pkgutil.walk_packages([str(PKG)], "krit_cli."):
        if info.name.startswith("krit_cli.cli"):
            continue
        mod = importlib.import_module(info.name)
        for obj in vars(mod).values():
            if isinstance(obj, CPUDispatcher) and obj.__module__ == info.name and obj._cache.__class__.__name__ != "NullCache":
                seen += 1
                assert isinstance(obj._cache._impl.locator, jitcache.LOCATORS), (info.name, obj.__name__)
    assert seen > 100
