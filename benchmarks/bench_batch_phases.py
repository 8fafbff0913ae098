"""CPU per run of a batch of small studies, by phase, in one process (issue 15 item 15).

Plans ``--n`` pitchfork studies (``--grid continuation.ds=...``) as ``krit run`` does, then runs
them one after another with ``krit_cli.batch.execute`` and reports the median CPU time
(``time.process_time``, so that the load of a shared machine counts less than in wall time) of
a whole run, of its figure and of the PNG rendering, after one warm-up run. Compare two
checkouts by running it with each on ``PYTHONPATH`` (default: this checkout), one after the other.

    python benchmarks/bench_batch_phases.py [--n 25]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=25)
    n = ap.parse_args().n
    if not os.environ.get("PYTHONPATH"):  # this checkout, unless PYTHONPATH names another
        sys.path.insert(0, str(ROOT))
    sys.argv = ["krit"]
    import krit_cli.batch as B
    import krit_cli.reports.continuation as RC
    import krit_cli.reports.plotting as P

    spent: dict[str, list[float]] = {}

    def timed(mod, name, key):
        f = getattr(mod, name)

        def g(*a, **k):
            t = time.process_time()
            r = f(*a, **k)
            spent.setdefault(key, []).append(time.process_time() - t)
            return r

        setattr(mod, name, g)

    timed(P, "render", "render png")
    timed(RC, "_figure", "figure (build + render)")
    vals = ",".join(f"{0.01 + 0.0001 * i:.4f}" for i in range(n))
    tmp = Path(tempfile.mkdtemp(prefix="krit-bench-phases-"))
    jobs, _, errors = B.plan([ROOT / "studies" / "pitchfork.yaml"], tmp / "out", [], [f"continuation.ds={vals}"])
    if errors:
        raise SystemExit("\n".join(errors))
    B._JOBS = jobs
    B._prefetch()
    runs = []
    for i in range(n):
        t = time.process_time()
        o = B.execute(i)
        runs.append(time.process_time() - t)
        if o.status != "ok":
            raise SystemExit(f"run {i + 1}: {o.status} {o.failures}")
    with open("/proc/loadavg") as fh:
        load = fh.read().split()[0]
    print(f"{n} runs, load {load}: CPU ms per run (median after the first)")
    print(f"  whole run: {1000 * statistics.median(runs[1:]):.1f}")
    for key, v in spent.items():
        print(f"  {key}: {1000 * statistics.median(v[1:]):.1f}")


if __name__ == "__main__":
    main()
