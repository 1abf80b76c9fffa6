"""What a results file records about its run: commit, date, command and machine.

Every benchmark writes these fields beside its numbers, so a result can be traced to the
code and the machine that produced it.

    from provenance import meta
    out.update(meta(__file__))
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path

from threadpoolctl import threadpool_info, threadpool_limits


def meta(script: str, command: str | None = None) -> dict:
    """Commit, date, command, cores, BLAS libraries and threads, Python and platform.

    Parameters
    ----------
    script : str
        The benchmark's ``__file__``.
    command : str, optional
        The command line to record; by default ``python benchmarks/<script> <argv>``.

    Returns
    -------
    dict
        The fields, ready to merge into a results file.
    """
    here = Path(script).resolve().parent
    git = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, check=False
    )
    with threadpool_limits(limits=1):
        blas = [
            {"library": i["internal_api"], "version": i.get("version"), "threads": i["num_threads"]}
            for i in threadpool_info()
        ]
    if command is None:
        command = " ".join(["python", f"benchmarks/{Path(script).name}", *sys.argv[1:]])
    return {
        "commit": git.stdout.strip() or "unknown",
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": command,
        "cores": os.cpu_count(),
        "blas": blas,
        "python": platform.python_version(),
        "platform": platform.platform(),
    }
