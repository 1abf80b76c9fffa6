"""``make demo``: build the paper's wing, find its flutter speed, reduce it in 0-150 Hz.

Prints the model size, the flutter speed, the leading MFLMR Hankel singular values
and, for several orders, the exact in-band and out-of-band H-infinity errors of
truncated and singularly perturbed MFLMR and BT models. Figures go to ``out/``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import wingrom as wr
from wingrom import aero


def main(out: str = "out") -> None:
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    wing = aero.Wing.seed()
    sys = wing.state_space(V=20.0, rho=1.225, damping="modal", zeta=0.02, outputs=["tip_heave"])
    print(
        f"seed wing: {wing.n_nodes} sections, {sys.n} states, stable={sys.is_stable()} "
        f"(built in {time.perf_counter() - t0:.3f} s)"
    )
    f = wing.natural_frequencies() / (2 * np.pi)
    print(f"structural modes: {f[0]:.2f} Hz ... {f[-1] / 1e3:.1f} kHz")
    res = aero.flutter(wing, rho=1.225, speeds=np.linspace(5.0, 150.0, 146))
    print(f"flutter: {res.speed:.2f} m/s at {res.frequency / (2 * np.pi):.2f} Hz ({res.kind})")
    res.plot(fmax=2 * np.pi * 200).savefig(outdir / "vg.png", dpi=110)

    band = (0.0, 2 * np.pi * 150.0)
    mf = wr.Balancer(sys, "mflmr", band)
    bt = wr.Balancer(sys, "bt")
    print("MFLMR Hankel singular values (first 12):")
    print("  " + " ".join(f"{s:.3e}" for s in mf.hsv[:12]))
    ref = wr.hinf_norm(sys)
    print(f"||G||_inf = {ref:.4e} (tip heave per gust velocity); errors below relative to it")
    print(f"{'order':>5} {'method':>7} {'elim':>9} {'stable':>6} {'in-band':>10} {'out-band':>10}")
    for r in (2, 4, 10, 20):
        for name, bal in (("mflmr", mf), ("bt", bt)):
            for elim in ("truncate", "spa"):
                rom = bal.reduce(r, elimination=elim)
                err = sys - rom
                e_in = wr.hinf_norm(err, band=band) / ref
                e_out = wr.hinf_norm(err, band=(band[1], np.inf)) / ref
                print(
                    f"{r:5d} {name:>7} {elim:>9} {rom.is_stable()!s:>6} {e_in:10.2e} {e_out:10.2e}"
                )
    print(f"figures in {outdir}/; total {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
