"""The numbers of ``wingrom estimate`` (default config) kept for docs/estimation.md.

Run: ``python scripts/estimate_run.py``. Runs ``wingrom estimate --quiet`` into a temporary
folder and writes its ``estimation.json``, with the commit, date, command and cores of the
run, to benchmarks/results/estimate_run.json.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
from datetime import UTC, datetime
from pathlib import Path

from wingrom.cli import main as wingrom
from wingrom.files import write_text

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "estimate_run.json"


def main() -> int:
    """Run the estimation scenario and keep its numbers."""
    git = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=False
    )
    with tempfile.TemporaryDirectory() as d:
        status = wingrom(["estimate", "--out", d, "--quiet"])
        if status:
            return status
        numbers = json.loads((Path(d) / "estimation.json").read_text(encoding="utf-8"))
    meta = {
        "commit": git.stdout.strip() or "unknown",
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": " ".join(["python", "scripts/estimate_run.py", *sys.argv[1:]]),
        "run": "wingrom estimate --quiet (default config)",
        "cores": os.cpu_count(),
        "python": platform.python_version(),
    }
    write_text(OUT, json.dumps({**meta, **numbers}, indent=2) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
