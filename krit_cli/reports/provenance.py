"""Provenance for ``manifest.json``: SHA-256 of the input files, krit's version and git commit,
the versions of the packages krit runs on, absolute paths.

Only reads files and asks git (``git rev-parse``) when krit runs from a checkout; never writes.
"""

from __future__ import annotations

import hashlib
import platform
import subprocess
from functools import lru_cache
from importlib import metadata
from pathlib import Path

#: distributions krit imports (its dependencies in pyproject.toml, plus numba's llvmlite)
PACKAGES = ("numpy", "scipy", "numba", "llvmlite", "matplotlib", "pydantic", "pydantic-core", "PyYAML",
            "typer", "click", "rich")


def sha256_file(path) -> str | None:
    """Hex SHA-256 of a file's bytes, or None if it cannot be read."""
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


def input_files(study_file, model) -> list[dict]:
    """Every file a run read: the study, the model file (user or tabulated), the tables."""
    out = []
    if study_file:
        out.append(("study", Path(study_file)))
    src = getattr(model, "source", "built-in")
    if src and src not in ("built-in", "tabulated") and Path(src).is_file():
        out.append(("model", Path(src)))
    for f in (getattr(model, "extras", None) or {}).get("input_files", ()):
        out.append(("table", Path(f)))
    seen, rows = set(), []
    for role, path in out:
        full = str(path.resolve())
        if full in seen:
            continue
        seen.add(full)
        rows.append({"role": role, "path": full, "sha256": sha256_file(full)})
    return rows


@lru_cache(maxsize=1)
def krit_source() -> dict:
    """krit's version, where it was imported from and, from a git checkout, the commit and
    whether the work tree has changes (``dirty``)."""
    from .. import __version__

    pkg = Path(__file__).resolve().parents[1]
    info = {"version": __version__, "path": str(pkg), "git_commit": None, "git_dirty": None}
    root = pkg.parent
    if (root / ".git").exists():
        try:
            head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                                  timeout=5)
            if head.returncode == 0:
                info["git_commit"] = head.stdout.strip()
                st = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                                    capture_output=True, text=True, timeout=5)
                info["git_dirty"] = bool(st.stdout.strip()) if st.returncode == 0 else None
        except (OSError, subprocess.SubprocessError):
            pass
    return info


@lru_cache(maxsize=1)
def package_versions() -> dict:
    """Python and the version of every package in :data:`PACKAGES` (None if not installed)."""
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out
