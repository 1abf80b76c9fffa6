"""The comparison study, its report (rendered in headless Chromium) and the CLI."""

from __future__ import annotations

import csv
import os
import re
import shutil
import subprocess
import sys as _sys

import matplotlib.image as mpimg
import numpy as np
import pytest
import scipy.signal as ss
from scipy.stats import pearsonr

import wingrom as wr
from wingrom import cli, report, study
from wingrom.experiments import comparison
from wingrom.study import config
from wingrom.study.models import excitation

# Every method but balanced POD, whose 4800-per-second impulse snapshots of the 78-input wing
# take ~20 s a model (it is tested against BT in test_projection and runs in `make demo`).
# In this process: these tests read the study's rows and report; that a local or remote
# cluster gives the same rows is tested in test_same_rows and test_executor.
SMALL = config.StudyConfig(
    methods=tuple(m for m in config.StudyConfig().methods if m != "bpod"),
    duration=20.0,
    extra_rates_hz=(400.0,),
    orders=(1, 2, 4, 10),
    paper_orders=(2, 4, 10),
    scheduler="none",
)


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    res = comparison.run_study(SMALL, out, progress=False)
    report.write_report(res)
    return res, out


def test_csv_has_the_documented_columns_and_every_case(small_study):
    _res, out = small_study
    with open(out / "study.csv", newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        rows = list(reader)
    assert header[:10] == [
        "model",
        "method",
        "elimination",
        "order",
        "stable",
        "r2",
        "acf_within",
        "hinf_band",
        "hinf_out",
        "seconds",
    ]
    assert "r2_400hz" in header and "acf_within_400hz" in header
    per_model = sum(1 if m in ("pod", "irka") else 2 for m in SMALL.methods) * len(SMALL.orders)
    assert len(rows) == 2 * per_model
    parsed = study.read_csv(out / "study.csv")
    for r in parsed:
        if r["method"] in ("bt", "mflmr") and r["stable"] is not None:
            assert r["stable"] is True


def test_csv_metrics_recompute_independently(small_study):
    _res, out = small_study
    rows = study.read_csv(out / "study.csv")
    series = np.load(out / "series.npz")
    row = next(
        r
        for r in rows
        if (r["model"], r["method"], r["elimination"], r["order"]) == ("modal", "mflmr", "spa", 4)
    )
    yt = series["modal/full/100hz"][:, 0]
    yr = series["modal/mflmr/spa/4/100hz"][:, 0]
    assert row["r2"] == pytest.approx(pearsonr(yt, yr)[0] ** 2, rel=1e-8)
    e = yr - yt
    acf = np.correlate(e, e, mode="full")[e.size - 1 :]
    acf /= acf[0]
    assert row["acf_within"] == pytest.approx(
        np.mean(np.abs(acf[1:]) <= 1.96 / np.sqrt(e.size)), abs=1e-9
    )
    # the full response in the archive is the 182-state model's, as scipy's dlsim gives it
    sysm = study.build_model(SMALL, "modal")
    u = excitation(SMALL, sysm, 100.0, SMALL.seed)
    Ad, Bd, Cd, Dd, _ = ss.cont2discrete((sysm.A, sysm.B, sysm.C, sysm.D), 0.01)
    yd = ss.dlsim((Ad, Bd, Cd, Dd, 0.01), u)[1][:, 0]
    assert np.allclose(yd, yt, rtol=0, atol=1e-8 * np.abs(yt).max())
    # in-band H-inf error: at least the peak of |G - Gr| on a dense grid, and close to it
    rom = wr.Balancer(sysm, "mflmr", SMALL.band_rad()).reduce(4, elimination="spa")
    w = np.linspace(0, SMALL.band_rad()[1], 20001)
    grid = np.linalg.norm((sysm - rom).freqresp(w)[0], axis=0).max()  # sigma_max of a row
    assert grid * (1 - 1e-9) <= row["hinf_band"] <= grid * 1.01


def test_every_bt_and_mflmr_model_of_the_wing_is_stable():
    """All orders up to the numerically minimal one, both damping models."""
    band = SMALL.band_rad()
    for damping in ("modal", "asjes"):
        sysm = study.build_model(SMALL, damping)
        for bal in (wr.Balancer(sysm, "bt"), wr.Balancer(sysm, "mflmr", band)):
            for r in range(1, bal.nmin + 1):
                for elim in ("truncate", "spa"):
                    assert bal.reduce(r, elimination=elim).is_stable(), (
                        damping,
                        bal.method,
                        r,
                        elim,
                    )


def test_report_states_the_paper_numbers(small_study):
    _res, out = small_study
    md = (out / "report.md").read_text()
    for number in ("98.28 %", "98.55 %", "58.16 %", "57.93 %", "96.86 %", "81.5 %"):
        assert number in md
    assert "Nyquist" in md and "Proteus" in md
    # the table is computed from the rows, not typed in
    rows = study.read_csv(out / "study.csv")
    v = next(
        r
        for r in rows
        if (r["model"], r["method"], r["elimination"], r["order"]) == ("modal", "mflmr", "spa", 10)
    )
    assert f"{100 * v['acf_within']:.2f} %" in md


def _chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        msg = "no chromium on PATH: install Debian's chromium (apt-get install chromium) to run it"
        if os.environ.get("CI"):  # CI installs it (.ci/run), so there a missing browser fails
            pytest.fail(msg)
        pytest.skip(msg)
    return exe


# Test-only probe: records script errors, then writes each image's natural size and box
# into the page so that a headless browser's DOM dump shows what rendered.
_PROBE = """<script>
window.__errors = [];
window.addEventListener('error', function (e) { window.__errors.push(String(e.message)); }, true);
window.addEventListener('load', function () {
  var imgs = Array.from(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; });
  var el = document.createElement('p');
  el.id = 'render-status';
  el.textContent = 'errors ' + window.__errors.length + ' images ' + ok.length + '/' +
    imgs.length + ' height ' + document.documentElement.scrollHeight + ' ' +
    imgs.map(function (i) {
      var r = i.getBoundingClientRect();
      return i.id + ':' + i.naturalWidth + 'x' + i.naturalHeight + '@' +
        Math.round(r.left + window.scrollX) + ',' + Math.round(r.top + window.scrollY) + ',' +
        Math.round(r.width) + ',' + Math.round(r.height);
    }).join(' ');
  el.style.display = 'none';  // in the DOM dump, not in the screenshot
  document.body.appendChild(el);
});
</script>"""


def test_html_report_renders_in_headless_chromium(small_study, tmp_path):
    _res, out = small_study
    html_text = (out / "report.html").read_text(encoding="utf-8")
    assert "<script" not in html_text  # the report itself carries no script
    probed = tmp_path / "report.html"
    probed.write_text(html_text.replace("</head>", _PROBE + "</head>", 1), encoding="utf-8")
    page = probed.resolve().as_uri()
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--hide-scrollbars",
        "--virtual-time-budget=10000",
    ]
    dom = subprocess.run(
        [_chromium(), *flags, "--dump-dom", page], capture_output=True, text=True, timeout=120
    ).stdout
    found = re.search(r'id="render-status"[^>]*>([^<]*)<', dom)
    assert found, dom[-2000:]
    status = found.group(1)
    m = re.match(r"errors (\d+) images (\d+)/(\d+) height (\d+) (.*)", status)
    assert m, status
    errors, ok, total, height = (int(x) for x in m.groups()[:4])
    assert errors == 0 and ok == total and total >= 12
    boxes = {}
    for item in m.group(5).split():
        name, rest = item.split(":")
        nat, box = rest.split("@")
        boxes[name] = (tuple(int(v) for v in nat.split("x")), tuple(int(v) for v in box.split(",")))
    # each embedded image has the pixel size of the PNG file the study wrote
    pngs = sorted(out.glob("*.png"))
    sizes = {mpimg.imread(p).shape[1::-1] for p in pngs}
    assert {nat for nat, _ in boxes.values()} <= sizes
    shot = tmp_path / "shot.png"
    subprocess.run(
        [_chromium(), *flags, f"--window-size=1100,{height}", f"--screenshot={shot}", page],
        capture_output=True,
        timeout=120,
        check=True,
    )
    img = mpimg.imread(shot)
    assert img.shape[:2] == (height, 1100)
    for name, (_nat, (x, y, w, h)) in boxes.items():
        assert w > 200 and h > 150, name
        crop = img[y + 2 : y + h - 2, x + 2 : x + w - 2, :3]
        ink = np.mean(np.any(crop < 0.9, axis=2))  # share of non-white pixels: axes, lines, text
        assert 0.01 < ink < 0.9, (name, ink)
        assert crop.std() > 0.05, name


def test_cli_print_config_parses(capsys):
    assert cli.main(["study", "--print-config"]) == 0
    import tomllib

    assert config.from_dict(tomllib.loads(capsys.readouterr().out)) == config.StudyConfig()


def test_cli_bad_config_exits_2_with_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    cases = [
        ("[wing]\nspeed = 3\n", "speed"),
        ('[wing]\nrho = "thin"\n', "rho"),
        ("[excitation]\nextra_rates_hz = [250.0]\n", "extra_rates_hz"),
        ("[reduction]\norders = [5, 182]\n", "orders"),
    ]
    argv = ["study", "--config", str(bad), "--out", str(tmp_path / "o")]
    # the process itself (exit status, nothing but the line on stderr) for one case ...
    bad.write_text(cases[0][0])
    p = subprocess.run(
        [_sys.executable, "-m", "wingrom.cli", *argv], capture_output=True, text=True, timeout=120
    )
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "speed" in lines[0] and str(bad) in lines[0], p.stderr
    # ... and the same entry point in this process for every case
    for text, key in cases:
        bad.write_text(text)
        assert cli.main(argv) == 2
        err = capsys.readouterr().err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and key in lines[0] and str(bad) in lines[0], err
        assert "Traceback" not in err


def test_cli_reduce_info_flutter(tmp_path, capsys):
    from benchdata import bench_path

    rom_path = tmp_path / "rom.npz"
    assert (
        cli.main(
            [
                "reduce",
                str(bench_path("CDplayer")),
                "--order",
                "8",
                "--method",
                "mflmr",
                "--band-hz",
                "0",
                "1000",
                "--out",
                str(rom_path),
            ]
        )
        == 0
    )
    rom = wr.load(rom_path)
    assert rom.n == 8 and rom.is_stable()
    full = wr.load(bench_path("CDplayer"))
    ref = wr.Balancer(full, "mflmr", (0, 2 * np.pi * 1000)).reduce(8, elimination="spa")
    assert np.allclose(rom.freqresp([1.0, 100.0]), ref.freqresp([1.0, 100.0]))
    assert cli.main(["info", str(bench_path("CDplayer")), "--hsv", "3"]) == 0
    out = capsys.readouterr().out
    assert "120 states" in out and f"{wr.Balancer(full, 'bt').hsv[0]:.4e}" in out
    assert cli.main(["flutter", "--vmin", "40", "--vmax", "100", "--points", "61"]) == 0
    assert "flutter: 69.5" in capsys.readouterr().out  # the config's zeta = 0.02
    args = ["flutter", "--vmin", "40", "--vmax", "100", "--points", "61", "--zeta", "0"]
    assert cli.main(args) == 0
    assert "flutter: 68." in capsys.readouterr().out
    assert (
        cli.main(["reduce", str(tmp_path / "none.mat"), "--order", "2", "--out", str(rom_path)])
        == 2
    )
    assert (
        cli.main(["reduce", str(bench_path("CDplayer")), "--order", "120", "--out", str(rom_path)])
        == 2
    )


def test_cli_study_runs_a_small_config(tmp_path, capsys):
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(
        '[wing]\nmodels = ["asjes"]\n[excitation]\nduration = 10.0\n'
        '[reduction]\nmethods = ["bt", "mflmr"]\norders = [2, 6]\n'
        '[report]\npaper_orders = [2, 6]\n[run]\nscheduler = "none"\n'
    )
    out = tmp_path / "o"
    assert cli.main(["study", "--config", str(cfg), "--out", str(out), "--quiet"]) == 0
    rows = study.read_csv(out / "study.csv")
    assert len(rows) == 2 * 2 * 2 and all(r["stable"] is True for r in rows)
    assert config.load(out / "config.toml").models == ("asjes",)  # the settings used are kept
    assert (out / "report.html").stat().st_size > 50_000 and capsys.readouterr().out == ""


def test_report_explains_its_tables_and_rests_whiteness_on_ljung_box(small_study):
    """The reading of the tables is in the report; ljung_p recomputes from series.npz."""
    _res, out = small_study
    md = (out / "report.md").read_text(encoding="utf-8")
    assert "## How to read the tables" in md and "truncation / singular-perturbation" in md
    assert "Ljung-Box p≥0.05" in md and "Ljung-Box p =" in md
    rows = study.read_csv(out / "study.csv")
    row = next(
        r
        for r in rows
        if (r["model"], r["method"], r["elimination"], r["order"]) == ("modal", "mflmr", "spa", 4)
    )
    series = np.load(out / "series.npz")
    e = series["modal/mflmr/spa/4/100hz"][:, 0] - series["modal/full/100hz"][:, 0]
    e = e - e.mean()
    N, h = e.size, SMALL.acf_max_lag
    c0 = float(e @ e)
    q = N * (N + 2) * sum((e[k:] @ e[:-k] / c0) ** 2 / (N - k) for k in range(1, h + 1))
    assert row["ljung_q"] == pytest.approx(q, rel=1e-8)
    assert set(series.files) >= {"modal/t", "modal/full/100hz"}
    assert not any("/bt/" in k for k in series.files)  # only what the figures draw


def test_error_model_gives_the_full_error_norms_slicot_ab13dd_and_lu():
    """The study's error norms use a minimal realisation of the full model; checked against
    SLICOT AB13DD (python-control) on the full error system and, in the band, against the
    full error system's response by dense LU at the peak and on a grid."""
    control = pytest.importorskip("control")
    from wingrom.study.models import build_model, error_model

    sys = build_model(config.StudyConfig(n_sections=4), "asjes")
    small = error_model(sys)
    assert small.n < sys.n  # 56 states, 32 of them numerically minimal
    band = (0.0, 2 * np.pi * 150.0)
    for method, r in (("bt", 4), ("mflmr", 10), ("bt", 20)):
        rom = wr.reduce(sys, r, method, band=band if method == "mflmr" else None)
        ref, _ = control.linfnorm((sys - rom).to_control(), tol=1e-12)  # SLICOT AB13DD
        assert wr.hinf_norm(small - rom, rtol=1e-10) == pytest.approx(float(ref), rel=1e-9)
        val, w = wr.hinf_norm(small - rom, band=band, rtol=1e-10, return_frequency=True)
        err = sys - rom

        def gain(x, err=err):
            g = err.C @ np.linalg.solve(1j * x * np.eye(err.n) - err.A, err.B) + err.D
            return float(np.linalg.norm(g, 2))

        assert gain(w) == pytest.approx(val, rel=1e-9)
        grid = np.linspace(*band, 3001)
        assert max(gain(x) for x in grid) <= val * (1 + 1e-9)
