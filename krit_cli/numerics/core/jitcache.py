"""numba's disk cache keyed on every jitted source of krit, not only the function's own file.

numba stamps a cached entry (``__pycache__/<module>.<function>-<line>.py311.nbi``) with a hash
of the source file that defines the function. A cached caller also holds the machine code of
the helpers it calls from *other* modules (numba links them in), so after an edit of a helper
(``core/linalg.py``) numba would load the callers' old code (``core/newton.py``,
``equilibria/steps.py``, ...). Here every cache entry of a krit source file is stamped
with the pair (hash of its own file, hash of all ``*.py`` under ``krit_cli/numerics`` and
``krit_cli/models``): any edit there makes every krit entry stale, and numba recompiles each
function on its next use and overwrites the entry in place (no files accumulate).

The locators are numba's own (``NUMBA_CACHE_DIR`` if set, else ``__pycache__`` next to the
source, else the user-wide cache directory), subclassed only to extend the stamp; functions
outside ``krit_cli`` (user model files) keep numba's default. :func:`install` runs when this
module is imported, from :mod:`.signatures`, which every jitted krit module imports before
it defines a cached function (``tests/test_jit_cache.py`` checks both properties). The tree
hash is computed once per process, at the first cached definition (about 1 ms for 0.5 MB).
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path

from numba.core import caching

PACKAGE = Path(__file__).resolve().parents[2]
TREES = ("numerics", "models")


@functools.lru_cache(maxsize=None)
def tree_hash(package: str = str(PACKAGE)) -> str:
    """SHA-256 over the relative paths and contents of every ``*.py`` under the jitted trees."""
    h = hashlib.sha256()
    root = Path(package)
    for tree in TREES:
        for path in sorted((root / tree).rglob("*.py")):
            h.update(path.relative_to(root).as_posix().encode())
            h.update(b"\0")
            h.update(path.read_bytes())
            h.update(b"\0")
    return h.hexdigest()


def _inside_package(py_file: str) -> bool:
    try:
        return os.path.commonpath([os.path.abspath(py_file), str(PACKAGE)]) == str(PACKAGE)
    except ValueError:  # different drives
        return False


class _TreeStamp:
    """Mixin: the stamp of a krit source is (numba's own file hash, :func:`tree_hash`)."""

    def get_source_stamp(self):
        return (super().get_source_stamp(), tree_hash())

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _inside_package(py_file):
            return None
        return super().from_function(py_func, py_file)


class KritUserProvidedCacheLocator(_TreeStamp, caching.UserProvidedCacheLocator):
    """``NUMBA_CACHE_DIR`` for krit sources, tree-stamped."""


class KritInTreeCacheLocator(_TreeStamp, caching.InTreeCacheLocator):
    """``__pycache__`` next to a krit source, tree-stamped."""


class KritUserWideCacheLocator(_TreeStamp, caching.UserWideCacheLocator):
    """The user-wide cache directory (read-only installs), tree-stamped."""


LOCATORS = (KritUserProvidedCacheLocator, KritInTreeCacheLocator, KritUserWideCacheLocator)


def install() -> None:
    """Put the tree-stamped locators first in numba's search order (idempotent)."""
    classes = caching.CacheImpl._locator_classes
    if classes[: len(LOCATORS)] != list(LOCATORS):
        classes[:] = list(LOCATORS) + [c for c in classes if c not in LOCATORS]


install()
