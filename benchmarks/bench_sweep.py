"""Shell sweep against one-process batch: 100 pitchfork studies (100 values of ``continuation.ds``).

Three ways to run the same 100 studies (each writes branches.csv, special_points.csv, diagram.png,
manifest.json into its own folder), warm numba cache (one run first fills it):

* ``shell``: one ``krit run`` process per study (measured on ``--shell-sample`` of them and
  scaled to 100, since that is the cost users pay today);
* ``batch -j 1``: ``krit run studies/pitchfork.yaml --grid continuation.ds=v1,...,v100 -j 1``;
* ``batch -j 2``: the same over two forked worker processes.

Also the start-up alone: ``krit --version`` (typer only) and ``python -c 'import krit_cli.cli'``.
Target (issue 15): batch of 100 in under 15 s warm on 2 cores.

    python benchmarks/bench_sweep.py [--n 100] [--shell-sample 5]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "studies" / "pitchfork.yaml"


def timed(cmd, cwd=ROOT) -> tuple[float, float]:
    """(wall, cpu of children) seconds of one command; fails loudly."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise SystemExit(f"failed ({p.returncode}): {' '.join(map(str, cmd))}\n{p.stderr}")
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--shell-sample", type=int, default=5)
    args = ap.parse_args()
    values = [f"{0.01 + 0.0001 * i:.4f}" for i in range(args.n)]
    krit = [sys.executable, "-m", "krit_cli.cli"]
    tmp = Path(tempfile.mkdtemp(prefix="krit-bench-sweep-"))
    try:
        timed(krit + ["run", str(STUDY), "--out", str(tmp / "warmup"), "--quiet"])  # fills the numba cache
        t_version, _ = timed(krit + ["--version"])
        t_import, _ = timed([sys.executable, "-c", "import krit_cli.cli"])
        shell = []
        for v in values[: args.shell_sample]:
            shell.append(timed(krit + ["run", str(STUDY), "--out", str(tmp / "shell" / v), "--quiet",
                                       "--set", f"continuation.ds={v}"])[0])
        per_shell = sum(shell) / len(shell)
        res = {}
        for jobs in (1, 2):
            out = tmp / f"batch{jobs}"
            wall, cpu = timed(krit + ["run", str(STUDY), "--out", str(out), "--quiet", "-j", str(jobs),
                                      "--grid", "continuation.ds=" + ",".join(values)])
            batch = json.loads((out / "batch.json").read_text())
            assert batch["runs"] == args.n and batch["failed"] == 0
            res[jobs] = (wall, cpu, batch["timings_s"]["plan_and_load"], sum(batch["timings_s"]["runs"]) / args.n)
        print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
        print(f"start-up: krit --version {t_version:.2f} s, import krit_cli.cli {t_import:.2f} s")
        print(f"shell: {per_shell:.2f} s per krit run -> {args.n} runs {per_shell * args.n:.1f} s")
        for jobs, (wall, cpu, plan, per) in res.items():
            print(f"batch -j {jobs}: {args.n} runs in {wall:.1f} s wall ({cpu:.1f} s CPU; plan+load {plan:.2f} s, "
                  f"{per * 1000:.0f} ms per run inside the batch)")
        print(f"target: batch of 100 on 2 cores < 15 s -> {'met' if res[2][0] * 100 / args.n < 15 else 'NOT met'}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
