"""Atomic output: files via temp name + fsync + ``os.replace``; whole directories staged.

krit owns its output folder and replaces it whole, so it must be sure the folder is its own:

* :func:`check_output_dir` (before any work) refuses a target that is a file, lies under a
  file, is the working directory or one of its ancestors, has a name too long for the file
  system once the staging prefix is added, or is a non-empty folder that krit did not
  write: its ``manifest.json`` must carry krit's marker (``"generator": "krit"``) and a
  ``krit_version``, and every entry of the folder must be one the manifest lists.
* :func:`output_lock` (held from before the computation to the end of writing) takes an
  exclusive ``flock`` on ``.NAME.lock`` next to the target: a second run to the same folder
  exits 2 instead of racing; the lock file is removed on every path (a kill -9 leaves the
  file, but the kernel drops the lock, and the next run reuses it).
* :func:`staged_directory` yields a fresh ``.NAME.tmp-*`` next to the target; when the
  block finishes the files are fsynced and the stage is swapped with the target in one
  ``renameat2(RENAME_EXCHANGE)`` where the platform has it (Linux), else in two renames
  (the old one is renamed away first and deleted only after the new one is in place). If
  the block raises, the stage is removed and the previous output is untouched.
* :func:`recover_leftovers` (under the lock) removes ``.NAME.tmp-*`` left by a killed run
  and puts back a ``.NAME.old-*`` that holds the only copy of the previous output.
* Folders and files get the permissions the umask gives (not mkdtemp's 0700 / 0600).
"""

from __future__ import annotations

import ctypes
import errno
import json
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

MANIFEST = "manifest.json"
MARKER_KEY, MARKER_VALUE = "generator", "krit"  # manifest["generator"] == "krit" marks a krit output
_LEGACY_KEYS = {"krit_version", "kind", "study", "files"}  # manifests written before the marker
_STAGE_EXTRA = len(".") + len(".tmp-") + 8  # what the staging name adds to the target's name


class OutputError(Exception):
    """The output directory cannot be used (exit status 2, reported before any work)."""


# ---------------------------------------------------------------------------------- umask


def current_umask() -> int:
    """The process umask (read from /proc where possible: no window with umask 0)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


_STAGES: set[str] = set()  # staging folders of this process that staged_directory will fsync and swap in


def write_bytes_atomic(path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same directory.

    Inside an open :func:`staged_directory` the file is written directly: nobody sees the stage
    until it is swapped in, and the stage fsyncs every file and itself before the swap, so a
    temporary name and two fsyncs per file would only repeat that (8 of 14 fsyncs of a run).
    """
    path = Path(path)
    if str(path.parent) in _STAGES:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        return
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~current_umask())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    _fsync_dir(path.parent)


def write_text_atomic(path, text: str) -> None:
    write_bytes_atomic(path, text.encode("utf-8"))


# ------------------------------------------------------------------------- ownership, checks


def krit_manifest_problem(out_dir: Path) -> str | None:
    """None when ``out_dir`` is a krit output (marker, version, only listed entries), else why not."""
    path = out_dir / MANIFEST
    if not path.is_file():
        return f"no {MANIFEST}"
    try:
        if path.stat().st_size > 50_000_000:
            return f"its {MANIFEST} is too large to be krit's"
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, UnicodeDecodeError):
        return f"its {MANIFEST} is not krit's (not readable JSON)"
    if not isinstance(data, dict) or not isinstance(data.get("krit_version"), str):
        return f"its {MANIFEST} is not krit's (no krit marker and version)"
    if data.get(MARKER_KEY) != MARKER_VALUE and not _LEGACY_KEYS <= set(data):
        return f"its {MANIFEST} is not krit's (no krit marker and version)"
    files = data.get("files")
    listed = {f for f in files if isinstance(f, str)} if isinstance(files, list) else set()
    listed.add(MANIFEST)
    foreign = sorted(p.name for p in out_dir.iterdir() if p.name not in listed or not (p.is_file() and
                                                                                       not p.is_symlink()))
    if foreign:
        shown = ", ".join(foreign[:5]) + (", ..." if len(foreign) > 5 else "")
        return f"it holds entries krit did not write ({shown})"
    return None


def _name_max(directory: Path) -> int:
    try:
        return os.pathconf(directory, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def resolve_output_dir(out_dir) -> Path:
    """The absolute target: a symlinked ``--out`` resolves to the folder it points at."""
    return Path(os.path.realpath(os.path.abspath(os.fspath(out_dir))))


def check_output_dir(out_dir) -> Path:
    """Refuse an unusable target (see the module docstring); returns the resolved target."""
    given = Path(out_dir)
    target = resolve_output_dir(given)
    cwd = Path(os.path.realpath(os.getcwd()))
    if target == cwd or target in cwd.parents:
        raise OutputError(f"{given}: refusing to use the working directory or a folder containing it as the "
                          f"output folder (krit replaces its output folder whole); choose a new subfolder")
    if len(os.fsencode(str(target))) + _STAGE_EXTRA >= 4096:
        raise OutputError(f"{given}: output path too long ({len(str(target))} characters)")
    # the nearest existing ancestor must be a writable directory
    ancestor = target.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    for part in target.relative_to(ancestor).parts:
        if len(os.fsencode(part)) + _STAGE_EXTRA > _name_max(ancestor):
            raise OutputError(f"{given}: the name '{part[:40]}...' is too long for the file system "
                              f"({len(part)} characters; at most {_name_max(ancestor) - _STAGE_EXTRA} for an output "
                              f"folder, as krit stages it under a longer hidden name)")
    if not ancestor.is_dir():
        raise OutputError(f"{given}: output path lies under {ancestor}, which is not a directory")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise OutputError(f"{given}: cannot create the output folder: {ancestor} is not writable")
    if target.exists() or given.is_symlink():
        if not target.is_dir():
            raise OutputError(f"{given}: output path exists and is not a directory")
        if any(target.iterdir()):
            why = krit_manifest_problem(target)
            if why is not None:
                raise OutputError(f"{given}: refusing to replace a non-empty directory that is not a krit output "
                                  f"({why}); krit owns and replaces its output folder: choose another --out")
    return target


# ---------------------------------------------------------------------------------- lock


def _lock_path(target: Path) -> Path:
    return target.parent / f".{target.name}.lock"


@contextmanager
def output_lock(out_dir):
    """Hold the exclusive lock of ``out_dir`` (creating its parent folders); OutputError if taken.

    Yields the resolved target. The lock file is removed when the block ends, however it ends.
    """
    import fcntl

    target = resolve_output_dir(out_dir)
    try:
        _makedirs(target.parent)
    except OSError as exc:
        raise OutputError(f"{out_dir}: cannot create the folder {target.parent}: {exc.strerror}") from None
    lock = _lock_path(target)
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise OutputError(f"{out_dir}: cannot write in {target.parent}: {exc.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise OutputError(f"another krit run is writing {out_dir} (lock {lock}); wait for it or choose "
                                  f"another --out") from None
            raise OutputError(f"{out_dir}: cannot lock {lock}: {exc.strerror}") from None
        try:  # the holder before us may have removed the file after we opened it: lock the live one
            same = os.fstat(fd).st_ino == os.stat(lock).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield target
    finally:
        try:
            os.unlink(lock)
        except OSError:
            pass
        os.close(fd)


def _makedirs(path: Path) -> None:
    """``mkdir -p`` with the umask's permissions."""
    path.mkdir(parents=True, exist_ok=True)


# ----------------------------------------------------------------------------- leftovers, swap


def _leftovers(target: Path, kind: str) -> list[Path]:
    prefix = f".{target.name}.{kind}-"
    try:
        names = os.listdir(target.parent)
    except OSError:
        return []
    return [target.parent / n for n in names if n.startswith(prefix) and len(n) == len(prefix) + 8]


def recover_leftovers(out_dir) -> list[str]:
    """Clean what a killed run left next to ``out_dir`` (call under :func:`output_lock`).

    A ``.NAME.old-*`` is put back when ``NAME`` is missing (the kill fell between the two
    renames of a non-atomic swap); other leftovers are deleted. Returns what was done.
    """
    target = resolve_output_dir(out_dir)
    done = []
    olds = sorted(_leftovers(target, "old"), key=lambda p: p.stat().st_mtime, reverse=True)
    if olds and not target.exists() and olds[0].is_dir() and krit_manifest_problem(olds[0]) is None:
        os.rename(olds[0], target)
        done.append(f"restored the previous output from {olds[0].name}")
        olds = olds[1:]
    for p in olds + _leftovers(target, "tmp"):
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)
            done.append(f"removed {p.name}")
    return done


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _renameat2():
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return None
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    fn.restype = ctypes.c_int
    return fn


def exchange(a: Path, b: Path) -> bool:
    """Swap the directories ``a`` and ``b`` atomically; False when the platform cannot."""
    fn = _renameat2()
    if fn is None:
        return False
    if fn(_AT_FDCWD, os.fsencode(str(a)), _AT_FDCWD, os.fsencode(str(b)), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV):
        return False
    raise OSError(err, os.strerror(err), str(b))


def exchange_supported(directory) -> bool:
    """Whether :func:`exchange` works in ``directory`` (tries it on two scratch folders)."""
    a = Path(tempfile.mkdtemp(prefix=".krit-xchg-", dir=directory))
    b = Path(tempfile.mkdtemp(prefix=".krit-xchg-", dir=directory))
    try:
        return exchange(a, b)
    except OSError:
        return False
    finally:
        os.rmdir(a)
        os.rmdir(b)


@contextmanager
def staged_directory(out_dir):
    """Yield a staging directory; on success it replaces ``out_dir`` (see module docstring)."""
    target = check_output_dir(out_dir)
    parent = target.parent
    _makedirs(parent)
    stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=parent))
    try:
        os.chmod(stage, 0o777 & ~current_umask())
        _STAGES.add(str(stage))
        try:
            yield stage
        finally:
            _STAGES.discard(str(stage))
        for f in stage.iterdir():
            if f.is_file():
                with open(f, "rb") as fh:
                    os.fsync(fh.fileno())
        _fsync_dir(stage)
        if target.exists() and exchange(stage, target):
            _fsync_dir(parent)
            shutil.rmtree(stage, ignore_errors=True)  # now holds the previous output
            return
        old = None
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=parent))
            os.rmdir(old)
            os.rename(target, old)
        try:
            os.rename(stage, target)
        except BaseException:
            if old is not None:
                os.rename(old, target)
            raise
        _fsync_dir(parent)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
