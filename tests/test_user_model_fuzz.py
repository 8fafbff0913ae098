"""Fuzz (hypothesis) of user model files with the common mistakes (issue 14).

Each generated file has 1-3 states, 1-2 parameters, an ``rhs`` (and maybe a ``jac``) of a
known linear system f_i = -(i + 1) x_i + p_0, with at most one mistake injected: an output
entry not written, an entry past the end, NaN / inf, an exception, a wrong signature, an
input overwritten. The file is loaded in-process (the probe runs in a child process, so a
crash of the probe cannot take pytest down, but a crash of the loaded model would). The
outcome must be a UserModelError naming the file and the function, or, for a file without
a mistake, a model whose values equal the closed form (exactly: the arithmetic is exact
for these inputs); never a crash, never a loaded model with a mistake.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from krit_cli.models.user import UserModelError, load_user_model

MISTAKES = ["none", "short", "long", "nan", "inf", "raise", "signature", "mutate", "raise_late"]


def _rhs_source(n, mistake, k):
    body = ["    s = 0.0"] + [f"    out[{i}] = -{i + 1}.0 * x[{i}] + p[0]" for i in range(n)]
    k = k % n
    if mistake == "short":
        del body[1 + k]
    elif mistake == "long":
        body.append(f"    out[{n + k}] = 1.0")
    elif mistake == "nan":
        body.append(f"    out[{k}] = np.nan")
    elif mistake == "inf":
        body.append(f"    out[{k}] = -np.inf")
    elif mistake == "raise":
        body.insert(0, "    raise ValueError('model not defined here')")
    elif mistake == "mutate":
        body.append(f"    x[{k}] = x[{k}] + 1.0")
    elif mistake == "raise_late":  # raises only far from the defaults: loads; a run would report it
        body.insert(0, "    if p[0] > 1e6:\n        raise ValueError('p0 too large')")
    sig = "def rhs(x, p):" if mistake == "signature" else "def rhs(x, p, out):"
    return "\n".join([sig] + body) + "\n"


def _jac_source(n, mistake, k):
    body = ["    J[:, :] = 0.0"] + [f"    J[{i}, {i}] = -{i + 1}.0" for i in range(n)]
    k = k % n
    if mistake == "short":  # J[k, k] (and, without the J[:, :] = 0, the off-diagonal) never written
        body = ["    s = 0.0"] + [f"    J[{i}, {i}] = -{i + 1}.0" for i in range(n) if i != k]
    elif mistake == "long":
        body.append(f"    J[{n + k}, {n + k}] = 1.0")
    elif mistake == "nan":
        body.append(f"    J[{k}, 0] = np.nan")
    elif mistake == "raise":
        body.insert(0, "    raise RuntimeError('no jacobian')")
    elif mistake == "signature":
        return "def jac(x, J):\n" + "\n".join(body) + "\n"
    return "def jac(x, p, J):\n" + "\n".join(body) + "\n"


@st.composite
def model_files(draw, where, mistake):
    n = draw(st.integers(1, 3))
    m = draw(st.integers(1, 2))
    k = draw(st.integers(0, 5))
    with_jac = where == "jac" or draw(st.booleans())
    defaults = [draw(st.sampled_from([0.0, 0.5, 2.0, -1.0])) for _ in range(n)]
    p0 = draw(st.sampled_from([0.0, 0.25, 3.0]))
    src = ["import numpy as np", ""]
    src.append("STATES = [" + ", ".join(f'{{"name": "s{i}", "default": {d}}}' for i, d in enumerate(defaults)) + "]")
    src.append("PARAMETERS = [" + ", ".join(f'{{"name": "q{j}", "default": {p0 if j == 0 else 1.0}}}'
                                             for j in range(m)) + "]")
    src.append(_rhs_source(n, mistake if where == "rhs" else "none", k))
    if with_jac:
        src.append(_jac_source(n, mistake if where == "jac" else "none", k))
    bad = mistake not in ("none", "raise_late")
    return "\n".join(src) + "\n", n, defaults, p0, where, mistake, bad


CASES = [("rhs", m) for m in MISTAKES] + [("jac", m) for m in ("short", "long", "nan", "raise", "signature")]


@pytest.mark.parametrize("where, mistake", CASES)
def test_user_model_mistakes_are_caught(where, mistake):
    """Every mistake kind, with sizes, defaults and positions drawn by hypothesis."""

    @settings(max_examples=2, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(model_files(where, mistake))
    def check(case):
        _check(*case)

    check()


def _check(text, n, defaults, p0, where, mistake, bad):
    folder = Path(tempfile.mkdtemp(prefix="krit-fuzz-"))
    path = folder / "model.py"
    path.write_text(text)
    try:
        model = load_user_model(path)
    except UserModelError as exc:
        msg = str(exc)
        assert bad, (text, msg)  # a correct file must load
        assert str(path) in msg and f"'{where}'" in msg, (text, msg)
        assert "Traceback" not in msg
        return
    assert not bad, ("a model with a mistake was accepted", where, mistake, text)
    x = np.array(defaults)
    p = np.array([p0] + [1.0] * (model.n_params - 1))
    expected = np.array([-(i + 1) * x[i] + p0 for i in range(n)])
    np.testing.assert_array_equal(model.evaluate(x, p), expected)
    if model.has_jac:
        np.testing.assert_array_equal(model.jacobian(x, p), np.diag([-(i + 1.0) for i in range(n)]))
