"""Write docs/reproduction.md from a finished study directory (default out/).

    wingrom study --out out/          # the full default study (about 6 minutes)
    python scripts/reproduction_doc.py out/

The tables are computed from out/study.csv by the report's own functions; the reading
below them is written for the numbers they show.
"""

from __future__ import annotations

import sys
from pathlib import Path

from wingrom import config
from wingrom.report import _md_table, notes, paper_table, summary_table
from wingrom.study import ModelResult, StudyResult, read_csv

READING = """\
## Reading

**Stability.** Every reduced model of `bt` and `mflmr`, truncated and singularly perturbed,
at every order of the sweep is asymptotically stable on both wings, as the theory promises
(the test suite checks every order up to the numerically minimal one). `flbt` (Gawronski-Juang,
indefinite Gramians) gives unstable SPA models at a few orders; snapshot POD and balanced POD
give mostly unstable models on this stiff, non-normal system (their Galerkin projections have
no stability guarantee), and IRKA is stable where it converges.

**Where the paper reproduces.** The qualitative story holds: the frequency-limited methods
reach R² ≥ 0.995 at lower orders than Moore's balanced truncation, and at 10 states on Model 1
the SPA error is much whiter than the truncation error (acf_within about 97 % against 82 %).
The SPA percentages themselves land within about 3 points of the paper's 98.28 / 98.55 / 96.86 %.

**Where it does not, and why.**
1. *The truncation percentages (58 %, 81.5 %) are far lower in the paper than ours.* Our wing is
   not the paper's Proteus model, but there is also a reason in the metric: the paper counts all
   lags 1..N-1, where the biased autocorrelation estimate shrinks towards zero, so the share is
   high unless the error is strongly coloured. A share near 58 % over all lags needs an error
   dominated by a slow oscillation, which our truncated models do not leave.
2. *"R² > 0.9995 down to 4 states" does not hold on our wing:* MFLMR needs about 9-11 states for
   0.9995 and 4-9 for 0.995. The paper's model has its first modes better separated from the
   rest than our strip-theory wing, whose first bending, first torsion and the aerodynamic lag
   states all sit below 30 Hz.
3. *SPA's white floor.* Singular perturbation changes D. Under white force inputs the SPA model
   passes D·u directly to the output, which adds a white component to the error: acf_within
   rises although the fit is not better (R² at low orders is lower with SPA than with
   truncation). This is a property of the paper's test, not of the reduced model's fidelity.
4. *100 Hz sampling.* At the paper's rate only 0-50 Hz of the 0-150 Hz band is visible; the
   columns at 500 Hz repeat every metric on a record that resolves the band. There the
   SPA-over-truncation advantage at 20 states mostly disappears, and more states are needed
   for the same R².
"""


def main(outdir: str = "out") -> None:
    out = Path(outdir)
    cfg = config.load(out / "config.toml")
    rows = read_csv(out / "study.csv")
    models = []
    for d in cfg.models:
        mr = ModelResult(d, 182, rows=[r for r in rows if r["model"] == d])
        models.append(mr)
    res = StudyResult(cfg, models, out, float("nan"))
    text = [
        "# Reproduction of the paper's Section IV",
        "",
        "Produced by `wingrom study --out out/` (the default configuration, `wingrom study "
        "--print-config`) and `python scripts/reproduction_doc.py out/`. The full report with "
        "every figure is `out/report.html`.",
        "",
        "## The paper's numbers beside ours",
        "",
        "`mflmr` is what the paper's source (Gugercin and Antoulas 2004) defines; `mflmr-seed` "
        "is the paper's literal step 6 (see docs/reduction.md). Orders are the lowest from "
        "which every larger order of the sweep meets the threshold (truncation / SPA).",
        "",
        _md_table(paper_table(res)),
        "",
        "## Lowest order per method",
        "",
        _md_table(summary_table(res)),
        "",
        READING,
        "## Notes on the metrics",
        "",
        *[f"- {x}" for x in notes(res)],
        "",
    ]
    Path("docs/reproduction.md").write_text("\n".join(text), encoding="utf-8")
    print("wrote docs/reproduction.md")


if __name__ == "__main__":
    main(*sys.argv[1:])
