"""CPU time of the quick study's report (``write_report``): this tree against a reference commit.

Writes benchmarks/results/report.json. The reference is the report of the same study
drawn by the source tree of ``--reference`` (a commit of this repository, extracted with
``git archive`` into a temporary folder), measured in the same run: each side runs in a
fresh Python process of its own source tree with one BLAS thread, computes the quick
study (``wingrom study --quick --scheduler none``, without its report) and then times
``write_report`` on that result ``--repeat`` times. The sides alternate, so drifting
load on a shared machine hits both alike, and the best time of each is quoted. Both
studies' ``study.csv`` are compared on every column but the timings: the two reports
draw the same numbers. CPU time (``time.process_time``) is the measure; wall time is
recorded beside it.

    python benchmarks/bench_report.py [--reference COMMIT] [--repeat 2]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from wingrom.files import write_text

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results" / "report.json"
#: The commit before the report drew each figure once (PNG and SVG, tight layout).
REFERENCE = "e7061c3"

# runs inside each side's process, with that side's wingrom on the path; it uses only
# names both sides have
_SIDE = r"""
import csv, dataclasses, hashlib, io, json, sys, time
from pathlib import Path
from threadpoolctl import threadpool_limits
import wingrom
from wingrom.study import config as c
try:
    from wingrom.experiments.comparison import run_study
except ImportError:  # a tree from before the experiments layer
    from wingrom.study import run_study
from wingrom.report import write_report

out, repeat = Path(sys.argv[1]), int(sys.argv[2])
cfg = dataclasses.replace(c.validate(c.quick(c.StudyConfig())), scheduler="none")
times = []
with threadpool_limits(limits=1):
    res = run_study(cfg, out, progress=False)
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        write_report(res)
        times.append((time.process_time() - c0, time.perf_counter() - w0))
rows = list(csv.DictReader(io.StringIO((out / "study.csv").read_text())))
keep = [k for k in rows[0] if k not in ("seconds", "setup_seconds")]
digest = hashlib.sha256(json.dumps([[r[k] for k in keep] for r in rows]).encode()).hexdigest()
figures = sorted(p.name for p in out.iterdir() if p.suffix in (".png", ".svg"))
print(json.dumps({"times": times, "rows": len(rows), "digest": digest, "figures": figures,
                  "source": str(Path(wingrom.__file__).parent)}))
"""


def _git(*args: str) -> str:
    return subprocess.run(
        ["git", "-C", str(ROOT), *args], capture_output=True, text=True, check=True
    ).stdout.strip()


def _side(src: Path, out: Path, repeat: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src), MPLBACKEND="Agg")
    env.update(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    run = subprocess.run(
        [sys.executable, "-c", _SIDE, str(out), str(repeat)],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    return json.loads(run.stdout.strip().splitlines()[-1])


def _main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reference", default=REFERENCE, help="commit of the reference report")
    ap.add_argument("--repeat", type=int, default=2, help="rounds of old and new, alternated")
    args = ap.parse_args()
    ref_commit = _git("rev-parse", args.reference)
    sides: dict[str, list[dict]] = {"reference": [], "this": []}
    load = [os.getloadavg()]
    with tempfile.TemporaryDirectory() as d:
        ref_src = Path(d) / "reference"
        ref_src.mkdir()
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", ref_commit, "src"],
            capture_output=True,
            check=True,
        ).stdout
        subprocess.run(["tar", "-x", "-C", str(ref_src)], input=archive, check=True)
        for k in range(args.repeat):
            for name, src in (("reference", ref_src / "src"), ("this", ROOT / "src")):
                sides[name].append(_side(src, Path(d) / f"{name}{k}", 1))
                load.append(os.getloadavg())
    best = {n: min(t for s in runs for t, _ in s["times"]) for n, runs in sides.items()}
    wall = {n: min(w for s in runs for _, w in s["times"]) for n, runs in sides.items()}
    digests = {s["digest"] for runs in sides.values() for s in runs}
    out = {
        "commit": _git("rev-parse", "HEAD"),
        "reference_commit": ref_commit,
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "command": "python benchmarks/bench_report.py " + " ".join(sys.argv[1:]),
        "cores": os.cpu_count(),
        "study": "wingrom study --quick --scheduler none",
        "rows": sides["this"][0]["rows"],
        "same_study_csv_but_timings": len(digests) == 1,
        "report_cpu_s": best,
        "report_wall_s": wall,
        "report_cpu_runs_s": {n: [s["times"][0][0] for s in r] for n, r in sides.items()},
        "ratio_this_over_reference_cpu": best["this"] / best["reference"],
        "figure_files": {n: len(r[0]["figures"]) for n, r in sides.items()},
        "load_average_1_5_15_before_and_after_each_run": load,
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    write_text(OUT, json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))
    print(
        f"write_report of the quick study: {best['this']:.2f} s CPU here, "
        f"{best['reference']:.2f} s at {ref_commit[:7]}: {best['this'] / best['reference']:.3f} "
        f"of the reference ({best['reference'] / best['this']:.1f}x faster); same study.csv: "
        f"{out['same_study_csv_but_timings']}"
    )
    if not out["same_study_csv_but_timings"]:
        raise SystemExit("the two sides drew different studies; the timing compares nothing")


if __name__ == "__main__":
    _main()
