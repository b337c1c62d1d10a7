"""What a workflow job pays before its work starts, and a figure job end to end.

Writes ``results/benchmarks/startup.csv`` and ``startup.png``.  Every row is a fresh interpreter,
timed ``--repeat`` times: wall time and CPU time (user + system of the child, from
``getrusage``; on a shared machine the CPU time varies far less than the wall time), min / median
/ max of each.

* ``start`` rows: what the rule's script imports at its top, as the job does: Snakemake's script
  preamble (a job of a ``script:`` rule unpickles its ``snakemake`` object, which imports
  Snakemake's ``script``, ``io``, ``logging`` modules) and the script's own imports (its source
  with everything but the top-level imports cut, run as ``python -c``).  The solvers' kernels
  are imported later, when a run is solved, and are not part of the start.
* ``floor`` rows: the pieces every job's start is made of: a bare interpreter, the preamble alone
  (what a ``shell:`` rule running ``python -m`` would not pay), numpy + h5py, and the libraries
  some jobs add (pandas, scipy.special, numba).
* ``job`` rows (``--jobs DIR``): the job scripts Snakemake generated (``snakemake --force <target>
  --skip-script-cleanup`` leaves them in ``.snakemake/scripts/``; copy them to DIR), each run end
  to end as Snakemake runs it (``python <script>`` in the repository root): start, work and writing.
  The job rewrites its outputs (the same bytes: every stage is deterministic).
* ``figure`` rows: one figure rendered from an existing results tree (``figures.preview`` of the
  configuration that made it, ``--config``), imports included; skipped when the tree has no outputs
  for it.

Targets (issue #20): a counts or simulate job's own start <= 0.7 s, a figure job <= 3 s end to end.

    python benchmarks/bench_startup.py [--repeat 5] [--config config/ci.yaml] [--figures fig02 fig15]
                                       [--jobs /tmp/jobs]
"""

from __future__ import annotations

import argparse
import ast
import os
import pickle
import re
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

from _common import ROOT, write_results

SCRIPTS = sorted((ROOT / "workflow" / "scripts").glob("*.py"))
# what the preamble of a `script:` job runs before the script (snakemake.script.PythonScript)
PREAMBLE = ("import sys, pickle\nimport snakemake.script\nfrom snakemake.logging import logger\n"
            "from snakemake.iocontainers import Snakemake\n")
FLOOR = {"bare interpreter": "pass",
         "Snakemake's script preamble": PREAMBLE,
         "numpy + h5py": "import numpy, h5py",
         "numpy + h5py + pandas": "import numpy, h5py, pandas",
         "numpy + h5py + scipy.special": "import numpy, h5py, scipy.special",
         "numpy + h5py + numba": "import numpy, h5py, numba"}


def import_block(script: Path) -> str:
    """The script's top-level imports (what runs before its work)."""
    tree = ast.parse(script.read_text())
    return "\n".join(ast.unparse(n) for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom)))


def timed(argv, repeat, env=None) -> dict:
    """min / median / max of wall and CPU time (s) of `repeat` runs of argv in the repository root."""
    walls, cpus = [], []
    for _ in range(repeat):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True, cwd=ROOT, env=env)
        walls.append(time.perf_counter() - t)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
    return {"min_s": min(walls), "median_s": statistics.median(walls), "max_s": max(walls),
            "cpu_min_s": min(cpus), "cpu_median_s": statistics.median(cpus), "cpu_max_s": max(cpus)}


def job_label(script: Path) -> str:
    """'rule: first output' of a Snakemake-generated job script (read from its pickled object)."""
    m = re.search(r"snakemake = pickle\.loads\((b'.*?'|b\".*?\")\);", script.read_text(), re.S)
    if m is None:
        return script.name
    sm = pickle.loads(ast.literal_eval(m.group(1)))
    return f"{sm.rule}: {sm.output[0]}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--config", default="config/ci.yaml", help="configuration of the existing results tree")
    ap.add_argument("--figures", nargs="*", default=["fig02", "fig07", "fig14", "fig15"])
    ap.add_argument("--jobs", type=Path, default=None, help="folder of Snakemake-generated job scripts to replay")
    a = ap.parse_args(argv)
    env = dict(os.environ, MPLBACKEND="Agg")
    rows = []
    for what, code in FLOOR.items():
        rows.append({"what": what, "kind": "floor", **timed([sys.executable, "-c", code], a.repeat, env)})
    for script in SCRIPTS:
        t = timed([sys.executable, "-c", PREAMBLE + import_block(script)], a.repeat, env)
        rows.append({"what": f"start of {script.stem}", "kind": "start", **t})
    for script in sorted(a.jobs.glob("*.py")) if a.jobs else []:
        t = timed([sys.executable, str(script)], max(1, a.repeat // 2), env)
        rows.append({"what": f"job {job_label(script)}", "kind": "job", **t})
    for fig in a.figures:
        out = Path("/tmp") / f"bench_startup_{fig}.png"
        cmd = [sys.executable, "-m", "cylimpact.figures.preview", fig, "--config", a.config, "--out", str(out)]
        try:
            t = timed(cmd, max(1, a.repeat // 2), env)
        except subprocess.CalledProcessError:
            print(f"{fig}: no outputs of {a.config} to draw it from (run the workflow first); skipped")
            continue
        rows.append({"what": f"{fig} end to end", "kind": "figure", **t})
    write_results(pd.DataFrame(rows), "startup", plot)


COLOURS = {"floor": "0.6", "start": "tab:blue", "job": "tab:green", "figure": "tab:orange"}


def plot(df, path):
    import matplotlib.pyplot as plt

    from _common import finish_figure

    fig, ax = plt.subplots(figsize=(8.5, 0.3 * len(df) + 1.4))
    y = range(len(df))
    ax.barh(y, df["median_s"], xerr=[df["median_s"] - df["min_s"], df["max_s"] - df["median_s"]],
            color=[COLOURS[k] for k in df["kind"]], alpha=0.8, label="wall (median, bars min–max)")
    ax.plot(df["cpu_median_s"], list(y), "k|", ms=9, mew=1.5, label="CPU time (median)")
    ax.set_yticks(list(y), df["what"], fontsize=7)
    ax.invert_yaxis()
    for x, label in ((0.7, "0.7 s: a job's start"), (3.0, "3 s: a figure job")):
        ax.axvline(x, color="0.4", ls="--", lw=0.8)
        ax.annotate(label, (x, -0.6), fontsize=7, ha="left", va="bottom")
    ax.set_xscale("log")
    ax.set_xlabel("s (log scale)")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("Start-up pieces (grey), each script's start (blue), whole jobs (green), figures (orange)",
                 fontsize=9)
    finish_figure(fig, path)


if __name__ == "__main__":
    main()
