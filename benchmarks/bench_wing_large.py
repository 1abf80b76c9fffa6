"""The large sparse wing: sparse flutter and the low-rank reduction.

1. 40 sections (560 states): the flutter speed by the sparse path
   (:func:`wingrom.aero.flutter.sparse_flutter`, shift-invert eigenvalues near the lowest
   structural modes) against the dense path (:func:`wingrom.aero.flutter`, all
   eigenvalues of ``E^{-1} A`` by LAPACK), same sweep, same run; the ratio of times.
2. 500 sections (7000 states): assembly as a sparse descriptor system and its flutter
   speed by the sparse path (the dense path is not run: 7000 x 7000 eigenvalue problems
   at every airspeed).
3. The low-rank reduction of the wing: one gust input per gust profile (a
   spanwise-uniform vertical gust, the sum of the per-section gust columns) and the tip
   heave output, ``V = 40`` m/s, Asjes damping 2 %. LR-ADI stalls on it (residuals and
   steps recorded, on the states :func:`~wingrom.lti.sparse.coupled_part` keeps);
   ``bt`` and ``mflmr`` (0-150 Hz) with ``solver="quadrature"`` (the Lyapunov equations
   integrated over the whole axis) and the low-rank ``flbt`` in 0-150 Hz (band Gramians
   by quadrature) reduce it. Reference in the same run: the dense path on the coupled
   states at 13 and 40 sections (``mflmr`` with ``equilibrate=False``, the same
   coordinates; ``bt`` and ``flbt``, whose HSVs do not depend on them, TB01ID-scaled). On 500
   sections: the time of ``Balancer(...)`` and ROM errors at 60 frequencies in band and
   40 above it against sparse solves of the full model, stability of orders 1-14, and
   for ``bt`` the error against twice the sum of the neglected HSVs.

One BLAS thread (threadpoolctl). Writes benchmarks/results/wing_large.json.
Run: ``python benchmarks/bench_wing_large.py`` (about 5-10 minutes on this machine).
"""

from __future__ import annotations

import json
import time
import warnings
from pathlib import Path

import numpy as np
from provenance import meta
from threadpoolctl import threadpool_limits

from wingrom.errors import WingromError
from wingrom.lti import hz_to_rad

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "wing_large.json"


SPEEDS_40 = np.linspace(40.0, 100.0, 13)
SPEEDS_500 = np.linspace(50.0, 90.0, 9)
V_REDUCE = 40.0  # m/s, below flutter (68.8 m/s)


def _flutter_40() -> dict:
    from wingrom import aero
    from wingrom.aero.flutter import sparse_flutter

    wing = aero.Wing.paper(n_sections=40)
    t = time.perf_counter()
    dense = aero.flutter(wing, speeds=SPEEDS_40, damping="asjes", zeta=0.0)
    t_dense = time.perf_counter() - t
    t = time.perf_counter()
    sparse = sparse_flutter(wing, speeds=SPEEDS_40, zeta=0.0)
    t_sparse = time.perf_counter() - t
    return {
        "sections": 40,
        "states": 14 * 40,
        "speeds": SPEEDS_40.tolist(),
        "dense_speed": dense.speed,
        "sparse_speed": sparse.speed,
        "rel_difference": abs(sparse.speed - dense.speed) / dense.speed,
        "dense_frequency": dense.frequency,
        "sparse_frequency": sparse.frequency,
        "dense_s": t_dense,
        "sparse_s": t_sparse,
        "sparse_over_dense_time": t_sparse / t_dense,
    }


def _flutter_500() -> tuple[dict, object]:
    from wingrom import aero
    from wingrom.aero.flutter import sparse_flutter

    t = time.perf_counter()
    wing = aero.Wing.paper(n_sections=500)
    t_wing = time.perf_counter() - t
    t = time.perf_counter()
    g = wing.sparse_state_space(V_REDUCE, damping="asjes", zeta=0.02)
    t_asm = time.perf_counter() - t
    t = time.perf_counter()
    res = sparse_flutter(wing, speeds=SPEEDS_500, zeta=0.0)
    t_fl = time.perf_counter() - t
    out = {
        "sections": 500,
        "states": g.n,
        "nnz_A": int(g.A.nnz),
        "nnz_E": int(g.E.nnz),
        "wing_build_s": t_wing,
        "sparse_assembly_s": t_asm,
        "speeds": SPEEDS_500.tolist(),
        "sparse_speed": res.speed,
        "sparse_frequency": res.frequency,
        "sparse_flutter_s": t_fl,
    }
    return out, wing


def _lowrank(wing, sections: int) -> dict:
    from wingrom.lti.lowrank import lradi
    from wingrom.lti.sparse import coupled_part

    g1 = coupled_part(_gust_profile(wing))[0]
    t = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            rc, ro = lradi(g1, [g1.B, g1.C.T], [False, True], max_iter=300, compression=False)
            out = {
                "residual_c": rc.residual,
                "residual_o": ro.residual,
                "iterations_c": rc.iterations,
                "iterations_o": ro.iterations,
                "converged": bool(rc.converged and ro.converged),
            }
        except Exception as exc:  # the benchmark records what failed
            out = {"error": f"{type(exc).__name__}: {exc}", "converged": False}
    out.update(
        sections=sections,
        states=g1.n,
        inputs="one spanwise-uniform gust (gust='uniform': the sum of the section columns)",
        outputs="tip_heave",
        V=V_REDUCE,
        seconds=time.perf_counter() - t,
        warnings=[str(w.message) for w in caught],
    )
    return out


WING_BAND = hz_to_rad((0.0, 150.0))  # rad/s


def _gust_profile(wing):
    return wing.sparse_state_space(V_REDUCE, damping="asjes", zeta=0.02, gust="uniform")


def _reduce(wing, sections: int, method: str, dense_reference: bool) -> dict:
    import wingrom as wr
    from wingrom.lti.sparse import coupled_part

    g = _gust_profile(wing)
    band = None if method == "bt" else WING_BAND
    solver = "lowrank" if method == "flbt" else "quadrature"
    t = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        bal = wr.Balancer(g, method, band, solver=solver)
    t_lr = time.perf_counter() - t
    info = bal.lowrank
    out = {
        "method": method,
        "solver": solver,
        "sections": sections,
        "states": g.n,
        "coupled_states": info.nstates,
        "band_rad_s": None if band is None else list(band),
        "lowrank_s": t_lr,
        "nodes": info.controllability.iterations,
        "band_step": info.band if method == "mflmr" else None,
        "error_estimate_c": info.controllability.residual,
        "error_estimate_o": info.observability.residual,
        "nreliable": info.nreliable,
        "nmin": bal.nmin,
        "hsv_rel": (bal.hsv / bal.hsv[0]).tolist(),
        "warnings": [str(w.message) for w in caught],
    }
    w_in = np.linspace(*WING_BAND, 60)
    w_out = np.geomspace(WING_BAND[1] * 1.01, 1e5, 40)
    t = time.perf_counter()
    G_in, G_out = g.freqresp(w_in), g.freqresp(w_out)
    out["full_freqresp_100_s"] = time.perf_counter() - t
    gmax = float(np.max(np.abs(G_in)))
    rows = []
    for r in range(1, min(14, bal.nmin) + 1):
        for elim in ("truncate", "spa"):
            rom = bal.reduce(r, elimination=elim)
            e_in = float(np.max(np.abs(G_in - rom.freqresp(w_in))))
            e_out = float(np.max(np.abs(G_out - rom.freqresp(w_out))))
            row = {
                "order": r,
                "elimination": elim,
                "stable": bool(rom.is_stable()),
                "inband_rel_error": e_in / gmax,
                "max_abs_error": max(e_in, e_out),
            }
            if method == "bt":
                row["twice_neglected_hsv"] = float(2 * np.sum(bal.hsv[r:]))
            rows.append(row)
    out["roms"] = rows
    out["unstable_orders"] = {}
    for elim in ("truncate", "spa"):
        bad = [str(x["order"]) for x in rows if x["elimination"] == elim and not x["stable"]]
        out["unstable_orders"][elim] = ", ".join(bad) or "none"
    if dense_reference:
        part = coupled_part(g)[0].to_dense()
        t = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            # mflmr's |.| of the GA right-hand side depends on the coordinates: the same ones
            # on both paths; bt's and flbt's HSVs do not, so TB01ID may scale the dense one
            de = wr.Balancer(part, method, band, equilibrate=method != "mflmr")
        out["dense_s"] = time.perf_counter() - t
        k = int(np.sum(de.hsv > 1e-6 * de.hsv[0]))
        out["hsv_above_1e-6"] = k
        out["hsv_max_rel_diff_above_1e-6"] = float(
            np.max(np.abs(bal.hsv[:k] - de.hsv[:k]) / de.hsv[:k])
        )
        out["rom8_lowrank_vs_dense"] = (
            float(np.max(np.abs(bal.reduce(8).freqresp(w_in) - de.reduce(8).freqresp(w_in)))) / gmax
        )
    return out


def main() -> None:

    from wingrom import aero
    from wingrom.files import write_text

    with threadpool_limits(limits=1):
        f40 = _flutter_40()
        print(
            f"40 sections: flutter dense {f40['dense_speed']:.10g} m/s ({f40['dense_s']:.1f} s), "
            f"sparse {f40['sparse_speed']:.10g} m/s ({f40['sparse_s']:.1f} s), rel diff "
            f"{f40['rel_difference']:.2e}, time ratio sparse/dense "
            f"{f40['sparse_over_dense_time']:.2f}"
        )
        f500, wing500 = _flutter_500()
        print(
            f"500 sections: n = {f500['states']}, wing {f500['wing_build_s']:.1f} s, assembly "
            f"{f500['sparse_assembly_s']:.2f} s, flutter {f500['sparse_speed']:.8g} m/s at "
            f"{f500['sparse_frequency']:.6g} rad/s in {f500['sparse_flutter_s']:.1f} s"
        )
        lr = [_lowrank(aero.Wing.paper(n_sections=40), 40), _lowrank(wing500, 500)]
        fl = []
        for method in ("bt", "mflmr", "flbt"):
            for sections in (13, 40, 500):
                wing = wing500 if sections == 500 else aero.Wing.paper(n_sections=sections)
                t = time.perf_counter()
                try:
                    fl.append(_reduce(wing, sections, method, sections != 500))
                except WingromError as exc:  # the benchmark records what failed, and goes on
                    seconds = time.perf_counter() - t
                    fl.append({"method": method, "sections": sections, "error": str(exc)})
                    fl[-1]["seconds_to_error"] = seconds
                    print(f"{method} {sections} sections: {exc}")
        for r in fl:
            if "error" in r:
                continue
            best = min(x["inband_rel_error"] for x in r["roms"] if x["order"] <= 8)
            unstable = sorted({x["order"] for x in r["roms"] if not x["stable"]})
            print(
                f"{r['method']} {r['sections']} sections (n = {r['states']}, coupled "
                f"{r['coupled_states']}): {r['solver']} {r['lowrank_s']:.1f} s"
                + (f", dense {r['dense_s']:.2f} s" if "dense_s" in r else "")
                + f", {r['nodes']} nodes, error estimates {r['error_estimate_c']:.2g} / "
                f"{r['error_estimate_o']:.2g}, best in-band error (orders <= 8) {best:.2e}"
                + (
                    f", HSVs above 1e-6 vs dense {r['hsv_max_rel_diff_above_1e-6']:.1e}"
                    if "dense_s" in r
                    else ""
                )
                + f", unstable orders {unstable}"
            )
        for r in lr:
            print(
                f"LR-ADI {r['sections']} sections: "
                + (
                    r["error"]
                    if "error" in r
                    else f"residuals {r['residual_c']:.3g} / {r['residual_o']:.3g} after "
                    f"{r['iterations_c']} / {r['iterations_o']} steps"
                )
                + f", {r['seconds']:.1f} s"
            )
    result = {
        **meta(__file__),
        "blas_threads": 1,
        "flutter_40": f40,
        "flutter_500": f500,
        "lowrank_gramians_adi": lr,
        "reductions": fl,
    }
    write_text(OUT, json.dumps(result, indent=2, default=float) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
