"""The run-time guards of a user model are cached by numba, keyed by the model file's SHA-256
(issue 14, probe cost): a second process loads them instead of compiling, a raising model is
still recorded through the cached code, and an edited file gets new guards."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

from conftest import ROOT

MODEL = '''\
import numpy as np
STATES = ["x", "y"]
PARAMETERS = [{"name": "mu", "default": 0.1}]
def rhs(x, p, out):
    if x[0] > 1.5:
        raise ValueError("x too large")
    out[0] = p[0] - x[0] * x[0] + OFFSET
    out[1] = -x[1]
'''

PROBE = textwrap.dedent('''\
    import json, sys
    import numpy as np
    from krit_cli.models.user import load_user_model
    from krit_cli.models.user_guard import model_failures
    m = load_user_model(sys.argv[1], probe=False)
    f = m.evaluate(np.array([0.5, 1.0]), np.array([0.1]))
    bad = m.evaluate(np.array([2.0, 3.0]), np.array([0.7]))
    print(json.dumps({"hits": sum(m.rhs.stats.cache_hits.values()), "f": f.tolist(),
                      "bad_is_nan": bool(np.all(np.isnan(bad))), "failures": model_failures(m)}))
''')


def _load(path, cache_dir):
    env = dict(os.environ, PYTHONPATH=str(ROOT), NUMBA_CACHE_DIR=str(cache_dir))
    r = subprocess.run([sys.executable, "-c", PROBE, str(path)], capture_output=True, text=True, env=env,
                       timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_guards_cached_per_model_file(tmp_path):
    cache = tmp_path / "numba-cache"
    model = tmp_path / "m.py"
    model.write_text(MODEL.replace("OFFSET", "0.0"))
    first = _load(model, cache)
    second = _load(model, cache)
    assert first["hits"] == 0 and second["hits"] == 1  # compiled once, then loaded from the cache
    for r in (first, second):
        assert abs(r["f"][0] - (0.1 - 0.25)) < 1e-15 and r["f"][1] == -1.0
        assert r["bad_is_nan"]
        assert len(r["failures"]) == 1 and "ValueError: x too large" in r["failures"][0]
        assert "x = 2, y = 3 and mu = 0.7" in r["failures"][0]  # the point recorded by the cached guard
    model.write_text(MODEL.replace("OFFSET", "1.0"))  # an edited model: new guards, new values
    edited = _load(model, cache)
    assert edited["hits"] == 0 and abs(edited["f"][0] - (0.1 - 0.25 + 1.0)) < 1e-15
