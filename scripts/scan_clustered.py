"""Stability of every reduced order of the clustered test systems (docs/reduction.md table).

Run: ``python scripts/scan_clustered.py``. For each system in tests/data/clustered/ and each
balanced method, counts the unstable reduced models over orders 1..nmin, by truncation and
by SPA, with the band [0, median |lambda|] for the banded methods. Writes
benchmarks/results/clustered.json (with the commit, date and command of the run).
"""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path

import numpy as np

import wingrom as wr
from wingrom.files import write_text

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from provenance import meta  # noqa: E402  (the benchmarks' one record of a run)

DATA = ROOT / "tests" / "data" / "clustered"
OUT = ROOT / "benchmarks" / "results" / "clustered.json"


def main() -> None:
    """Scan every order of every clustered system; print a line each and write the JSON."""
    warnings.simplefilter("ignore")
    systems: dict = {}
    for path in sorted(DATA.glob("*.npz")):
        sys_ = wr.load(path)
        band = (0.0, float(np.median(np.abs(sys_.poles()))))
        entry: dict = {"n": sys_.n, "band_rad_s": list(band)}
        for method in ("bt", "mflmr", "mflmr-paper"):
            bal = wr.Balancer(sys_, method, None if method == "bt" else band)
            row: dict = {"nmin": bal.nmin}
            worst = -np.inf
            for elim in ("truncate", "spa"):
                bad = []
                for r in range(1, bal.nmin + 1):
                    re = float(bal.reduce(r, elimination=elim).poles().real.max())
                    if re >= 0:
                        bad.append(r)
                        worst = max(worst, re)
                row[f"{elim}_unstable"] = len(bad)
                row[f"{elim}_unstable_orders"] = bad
            row["max_re_unstable"] = None if worst == -np.inf else worst
            entry[method] = row
            print(
                f"{path.stem} (n = {sys_.n}) {method}: nmin {bal.nmin}; truncation unstable "
                f"{row['truncate_unstable']}, SPA unstable {row['spa_unstable']}; "
                f"max Re {worst:.3g}"
            )
        systems[path.stem] = entry
    command = " ".join(["python", "scripts/scan_clustered.py", *sys.argv[1:]])
    write_text(OUT, json.dumps({**meta(__file__, command), "systems": systems}, indent=2) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
