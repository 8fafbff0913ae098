"""Generated, disk-cached rhs for a packed tabulated aircraft (the fast path of models/aircraft/tabulated.py).

The packed programs (``idata``) are decoded here into straight-line Python source: one
expression per coefficient, table look-ups with literal offsets into the data array, and
the data arrays as module globals (numba freezes them as constants, so breakpoint counts
and offsets are compile-time constants). The module is written to a cache directory under
a name that hashes the source, the data and the krit sources it calls, and compiled with
``cache=True``: the first use of a description compiles it (seconds); later processes load
the machine code from the numba cache.

Cache directory: ``$KRIT_CACHE_DIR/tabulated`` or ``~/.cache/krit/tabulated``.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
from pathlib import Path

import numpy as np

from .tables import HEADER, LINEAR

_R2D = "57.29577951308232"


def cache_dir() -> Path:
    base = os.environ.get("KRIT_CACHE_DIR")
    root = Path(base) if base else Path.home() / ".cache" / "krit"
    return root / "tabulated"


def _krit_sources_hash() -> str:
    h = hashlib.sha256()
    here = Path(__file__).resolve().parent
    for path in (here / "tabulated.py", here / "tabulated_codegen.py", here / "tables.py"):
        h.update(path.read_bytes())
    return h.hexdigest()


def generate_source(fdata: np.ndarray, idata: np.ndarray) -> str:
    """Python source of ``rhs(x, p, out)`` equivalent to the interpreter kernel on (fdata, idata)."""
    from . import tabulated as T

    f = lambda k: repr(float(fdata[k]))  # noqa: E731
    nctrl, nder, nvar = int(idata[T.I_NCTRL]), int(idata[T.I_NDER]), int(idata[T.I_NVAR])
    tabbase = int(idata[T.I_TABBASE])
    lines = []
    emit = lines.append

    def var(slot):
        return f"v{slot}" if slot < nvar else f"w{slot - nvar}"

    def table_call(tid, args):
        hdr = tabbase + HEADER * tid
        nd, method, n0, n1, n2, b0, b1, b2, vo = (int(v) for v in idata[hdr:hdr + HEADER])
        a = list(args) + ["0.0"] * (3 - len(args))
        if method == LINEAR and nd == 1:
            return f"lin1(_F, {b0}, {n0}, {vo}, {a[0]})"
        if method == LINEAR and nd == 2:
            return f"lin2(_F, {b0}, {n0}, {b1}, {n1}, {vo}, {a[0]}, {a[1]})"
        if method == LINEAR and nd == 3:
            return f"lin3(_F, {b0}, {n0}, {b1}, {n1}, {b2}, {n2}, {vo}, {a[0]}, {a[1]}, {a[2]})"
        if method != LINEAR and nd == 1:
            return f"spl1(_F, {b0}, {n0}, {vo}, {a[0]})"
        if method != LINEAR and nd == 2:
            return f"spl2(_F, {b0}, {n0}, {b1}, {n1}, {vo}, {a[0]}, {a[1]})"
        return f"table_eval(_F, _I, {hdr}, {a[0]}, {a[1]}, {a[2]})"  # 3-D spline (slow to compile)

    def program(off):
        nt = int(idata[off])
        k = off + 1
        terms = []
        for _ in range(nt):
            tid, cidx, na = int(idata[k]), int(idata[k + 1]), int(idata[k + 2])
            k += 3
            parts = [f(cidx)]
            axes = [var(int(idata[k + j])) for j in range(na)]
            k += na
            if tid >= 0:
                parts.append(table_call(tid, axes))
            nf = int(idata[k])
            k += 1
            parts.extend(var(int(idata[k + j])) for j in range(nf))
            k += nf
            terms.append(" * ".join(parts))
        return " + ".join(terms) if terms else "0.0"

    S, B, C = f(T.F_S), f(T.F_B), f(T.F_CBAR)
    emit("def rhs(x, p, out):")
    body = [
        "v0 = x[0]", "v1 = x[1]", "v2 = abs(v1)", "v3 = 1.0 if v1 >= 0.0 else -1.0",
        "v4 = x[2]", "v5 = x[3]", "v6 = x[4]", "v7 = x[5]",
        f"v8 = 0.5 * {B} * v4 / v7", f"v9 = 0.5 * {C} * v5 / v7", f"v10 = 0.5 * {B} * v6 / v7",
        f"v13 = p[{nctrl}]", f"v14 = p[{nctrl + 1}]",
        f"rho, asound = atmosphere(v13, {int(idata[T.I_UNITS])}, {int(idata[T.I_ATMOS])})",
        "v11 = v7 / asound", "v12 = 0.5 * rho * v7 * v7",
    ]
    body += [f"v{T.N_FIXED_VARS + i} = p[{i}]" for i in range(nctrl)]
    body += [f"w{j} = v{j} * {_R2D}" for j in range(T.N_FIXED_VARS + nctrl)]
    derdir, coefdir = int(idata[T.I_DERDIR]), int(idata[T.I_COEFDIR])
    base = T.N_FIXED_VARS + nctrl
    for i in range(nder):
        body.append(f"v{base + i} = {program(int(idata[derdir + i]))}")
        body.append(f"w{base + i} = v{base + i} * {_R2D}")
    names = ("c0", "cy", "c2", "cl", "cm", "cn")
    for j, name in enumerate(names):
        body.append(f"{name} = {program(int(idata[coefdir + j]))}")
    if int(idata[T.I_AXES]) == 1:
        body += ["ca = math.cos(v0)", "sa = math.sin(v0)", "cx = -c0 * ca + c2 * sa", "cz = -c0 * sa - c2 * ca"]
    else:
        body += ["cx = c0", "cz = c2"]
    body += [f"dx = {f(T.F_XCGR)} - v14", "cm += cz * dx", f"cn -= cy * dx * {C} / {B}",
             f"thrust = {program(int(idata[int(idata[T.I_THRUST])]))}",
             f"rigid_body(x, out, {S}, {B}, {C}, {f(T.F_M)}, {f(T.F_G)}, {f(T.F_IXX)}, {f(T.F_IYY)}, "
             f"{f(T.F_IZZ)}, {f(T.F_IXZ)}, {f(T.F_HX)}, cx, cy, cz, cl, cm, cn, thrust, v12)"]
    lines += ["    " + b for b in body]
    header = [
        '"""Generated by krit_cli.models.aircraft.tabulated_codegen; do not edit (the name is a content hash)."""',
        "import math",
        "import numpy as np",
        "from numba import njit",
        "from krit_cli.numerics.core.signatures import RHS_SIG",
        "from krit_cli.models.aircraft.tables import lin1, lin2, lin3, spl1, spl2, table_eval",
        "from krit_cli.models.aircraft.tabulated import atmosphere, rigid_body",
        "",
        "_F = np.load(__file__[:-3] + '_f.npy')",
        "_I = np.load(__file__[:-3] + '_i.npy')",
        "_F.flags.writeable = False",
        "_I.flags.writeable = False",
        "",
        "",
        "@njit(RHS_SIG, cache=True)",
    ]
    return "\n".join(header + lines) + "\n"


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _npy_bytes(arr) -> bytes:
    import io

    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(arr))
    return buf.getvalue()


def generated_rhs(fdata: np.ndarray, idata: np.ndarray, name: str = "model"):
    """The compiled generated rhs for the packed arrays (written to and loaded from the cache directory).

    Raises OSError if the cache directory cannot be written.
    """
    src = generate_source(fdata, idata)
    h = hashlib.sha256()
    h.update(src.encode())
    h.update(np.ascontiguousarray(fdata).tobytes())
    h.update(np.ascontiguousarray(idata).tobytes())
    h.update(_krit_sources_hash().encode())
    safe = "".join(c if c.isalnum() else "_" for c in name)[:40]
    modname = f"krit_tab_{safe}_{h.hexdigest()[:20]}"
    d = cache_dir()
    d.mkdir(parents=True, exist_ok=True)
    path = d / f"{modname}.py"
    if not path.exists():
        _atomic_write(d / f"{modname}_f.npy", _npy_bytes(fdata))
        _atomic_write(d / f"{modname}_i.npy", _npy_bytes(idata))
        _atomic_write(path, src.encode())
    if modname in sys.modules:
        return sys.modules[modname].rhs
    spec = importlib.util.spec_from_file_location(modname, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[modname] = module
    spec.loader.exec_module(module)
    return module.rhs
