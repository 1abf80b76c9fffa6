"""One step of the exported C controller against the camera's frame period, one thread.

The controller is a saved ``controller.npz`` (``--controller``, e.g. from ``wingrom suppress``)
or, by default, a stable map of the size ``wingrom suppress`` designs by default (14 states,
the 26 markers' 52 pixel offsets in, one flap command out). Its C export (double and float) is
compiled with ``cc -O2`` into a driver that times a million steps; the reference measured in
the same run is the same map stepped in Python/numpy (``A @ x + B @ y``), and the budget is the
frame period. Writes benchmarks/results/export.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from wingrom.files import write_text
from wingrom.suppression.export import DiscreteMap, export

OUT = Path(__file__).resolve().parent / "results" / "export.json"
STEPS = 1_000_000

DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "PREFIX.h"
int main(void)
{
    static TYPE y[WINGROM_NY], u[WINGROM_NU];
    struct timespec t0, t1;
    double sink = 0;
    long k;
    int i;
    PREFIX_reset();
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (k = 0; k < STEPS; ++k) {
        for (i = 0; i < WINGROM_NY; ++i) {
            y[i] = (TYPE)((k + i) % 7) * (TYPE)0.01;
        }
        PREFIX_step(y, u);
        sink += u[0];
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    printf("%.6f %g\n", ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / STEPS, sink);
    return 0;
}
"""


def _default_map(nx: int = 14, ny: int = 52, nu: int = 1, seed: int = 0) -> dict:
    """A stable random discrete map of the given size (spectral radius 0.95)."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((nx, nx))
    A *= 0.95 / np.max(np.abs(np.linalg.eigvals(A)))
    return {"A": A, "B": rng.standard_normal((nx, ny)), "C": rng.standard_normal((nu, nx)),
            "D": np.zeros((nu, ny)), "dt": 1 / 500}  # fmt: skip


def _c_step_ns(folder: Path, prefix: str, ctype: str, cc: str) -> float:
    """Nanoseconds per step of the compiled export (best of three runs)."""
    src = DRIVER.replace("PREFIX", prefix).replace("TYPE", ctype).replace("STEPS", str(STEPS))
    (folder / f"drive_{prefix}.c").write_text(src)
    exe = folder / f"drive_{prefix}"
    subprocess.run([cc, "-std=c99", "-O2", "-o", str(exe), str(folder / f"drive_{prefix}.c"),
                    str(folder / f"{prefix}.c")], check=True)  # fmt: skip
    return min(float(subprocess.run([str(exe)], capture_output=True, text=True, check=True)
                     .stdout.split()[0]) for _ in range(3))  # fmt: skip


def _python_step_ns(m: DiscreteMap, steps: int = 20_000) -> float:
    """Nanoseconds per step of the same map in numpy (best of three)."""
    y = np.full(m.B.shape[1], 0.01)
    best = np.inf
    for _ in range(3):
        x = np.zeros(m.A.shape[0])
        t0 = time.perf_counter()
        for _ in range(steps):
            _u = m.C @ x + m.D @ y
            x = m.A @ x + m.B @ y
        best = min(best, (time.perf_counter() - t0) / steps * 1e9)
    return best


def _main() -> None:
    """Run the benchmark and write its JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controller", help="a controller.npz (default: a map of the default size)")
    ap.add_argument("--frame-rate", type=float, default=500.0, help="camera frames/s")
    args = ap.parse_args()
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if cc is None:
        raise SystemExit("bench_export: no C compiler on PATH (install gcc or set CC)")
    if args.controller:
        with np.load(args.controller) as z:
            ctrl = {k: z[k] for k in z.files}
        source = Path(args.controller).name
    else:
        ctrl, source = _default_map(), "random stable map, 14 states, 52 pixels, 1 flap"
    m = DiscreteMap.of(ctrl)
    with threadpool_limits(1), tempfile.TemporaryDirectory() as tmp:
        export(m.__dict__ | {"feedback_sign": m.feedback_sign}, tmp)
        double_ns = _c_step_ns(Path(tmp), "wingrom_controller", "double", cc)
        float_ns = _c_step_ns(Path(tmp), "wingrom_controller_f", "float", cc)
        py_ns = _python_step_ns(m)
    period_ns = 1e9 / args.frame_rate
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, cwd=Path(__file__).parent).stdout.strip()  # fmt: skip
    res = {
        "controller": source,
        "shape_nx_ny_nu": list(m.shape),
        "c_double_ns_per_step": round(double_ns, 1),
        "c_float_ns_per_step": round(float_ns, 1),
        "python_ns_per_step": round(py_ns, 1),
        "python_over_c_double": round(py_ns / double_ns, 1),
        "frame_period_ns": round(period_ns, 1),
        "c_double_fraction_of_frame": round(double_ns / period_ns, 6),
        "c_float_fraction_of_frame": round(float_ns / period_ns, 6),
        "commit": commit,
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "machine": {
            "cores": os.cpu_count(),
            "cpu": platform.processor() or platform.machine(),
            "blas_threads": 1,
            "cc": Path(cc).name,
        },
        "command": "python benchmarks/bench_export.py"
        + (f" --controller {source}" if args.controller else ""),
    }
    print(
        f"C step (double) {double_ns:.0f} ns, (float) {float_ns:.0f} ns; numpy {py_ns:.0f} ns "
        f"({py_ns / double_ns:.1f}x the C step); frame period {period_ns / 1e3:.0f} us: "
        f"the C step takes {100 * double_ns / period_ns:.3f} % (double), "
        f"{100 * float_ns / period_ns:.3f} % (float) of it"
    )
    write_text(OUT, json.dumps(res, indent=2) + "\n")


if __name__ == "__main__":
    _main()
