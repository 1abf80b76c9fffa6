"""Exported C controllers compiled with the system C compiler and run against the Python map."""

import os
import re

import numpy as np
import pytest
import scipy.io
from ccompile import build, needs_cc

from wingrom.aero.flaps import Flap
from wingrom.aero.section import TypicalSection
from wingrom.errors import ModelError, WingromError
from wingrom.lti.simulate import discretize
from wingrom.suppression import lqg
from wingrom.suppression.export import (
    C_FILES,
    MAT_FILE,
    MAX_STATES,
    DiscreteMap,
    export,
    export_schedule,
)


def _controller():
    ts = TypicalSection(flap=Flap(hinge=0.8))
    vf = ts.flutter().speed
    plant = ts.state_space(1.2 * vf, "flaps+gust").select(outputs=["h", "alpha"])
    return plant, lqg(plant, 0.05, effort_weight=1.0, noise_px=1e-3)


def _closed_loop(plant, ctrl, n_steps, seed=3):
    """Measurements and commands of the Python loop: ZOH plant, random gust, one frame delay."""
    Ad, Bd = discretize(plant, 0.05)[:2]
    rng = np.random.default_rng(seed)
    w = rng.standard_normal((n_steps, plant.ninputs - 1))
    x, xc = np.zeros(plant.n), ctrl.initial_state()
    ys, us = np.empty((n_steps, plant.noutputs)), np.empty((n_steps, 1))
    for k in range(n_steps):
        ys[k] = plant.C @ x
        us[k] = ctrl.feedback_sign * (ctrl.command(xc) + ctrl.D @ ys[k])
        xc = ctrl.step(xc, ys[k])
        x = Ad @ x + Bd @ np.concatenate([us[k], w[k]])
    return ys, us


@needs_cc
def test_compiled_controller_reproduces_python_for_10000_steps(tmp_path):
    plant, k = _controller()
    export(k, tmp_path)
    ny, nu = k.B.shape[1], k.C.shape[0]
    header = (tmp_path / "wingrom_controller.h").read_text()
    assert f"#define WINGROM_NX {k.n}" in header and f"#define WINGROM_NY {ny}" in header
    assert "void wingrom_controller_step(const double y[WINGROM_NY], double u[WINGROM_NU]);" in (
        header
    )

    # the float variant is float arithmetic only: no double and no library call in its code
    code = re.sub(r"/\*.*?\*/", "", (tmp_path / "wingrom_controller_f.c").read_text(), flags=re.S)
    assert "double" not in code and "math.h" not in code and "fma" not in code

    ys, ref = _closed_loop(plant, k, 10_000)
    assert np.max(np.abs(ref)) > 0
    for prefix, rtol in (("wingrom_controller", 1e-12), ("wingrom_controller_f", 1e-5)):
        so, ctype = build(tmp_path, prefix)
        getattr(so, f"{prefix}_reset")()
        y_buf, u_buf = (ctype * ny)(), (ctype * nu)()
        got = np.empty_like(ref)
        for i, y in enumerate(ys):  # the Python loop's measurements, frame by frame
            y_buf[:] = [float(v) for v in y]
            getattr(so, f"{prefix}_step")(y_buf, u_buf)
            got[i] = u_buf[:]
        err = np.max(np.abs(got - ref)) / np.max(np.abs(ref))
        assert err < rtol, (prefix, err)


@needs_cc
def test_reset_restarts_and_sign_is_applied(tmp_path):
    m = {"A": [[0.5]], "B": [[1.0]], "C": [[2.0]], "D": [[0.25]], "dt": 0.01,
         "feedback_sign": -1}  # fmt: skip
    export(m, tmp_path)
    so, ctype = build(tmp_path, "wingrom_controller")
    y = np.ones((4, 1))
    expect = DiscreteMap.of(m).simulate(y).ravel()  # -(2 x + 0.25 y): -0.25, -2.25, -3.25, ...
    assert expect.tolist() == [-0.25, -2.25, -3.25, -3.75]
    for _ in range(2):
        so.wingrom_controller_reset()
        out = []
        for v in y:
            u = (ctype * 1)()
            so.wingrom_controller_step((ctype * 1)(*v), u)
            out.append(u[0])
        assert out == expect.tolist()


def test_mat_file_holds_the_map_for_simulink(tmp_path):
    _, k = _controller()
    export(k, tmp_path)
    m = scipy.io.loadmat(tmp_path / MAT_FILE)
    for key in "ABCD":
        np.testing.assert_array_equal(m[key], getattr(k, key))
    assert float(m["dt"].squeeze()) == k.dt and float(m["feedback_sign"].squeeze()) == 1
    assert [str(s.squeeze()) for s in m["input_names"].ravel()] == list(k.input_names)
    assert [str(s.squeeze()) for s in m["output_names"].ravel()] == list(k.output_names)


def test_python_map_equals_controller_steps():
    _, k = _controller()
    y = np.random.default_rng(0).standard_normal((50, k.B.shape[1]))
    got = DiscreteMap.of(k).simulate(y)
    x, ref = k.initial_state(), []
    for yk in y:
        ref.append(k.command(x))
        x = k.step(x, yk)
    np.testing.assert_allclose(got, np.array(ref), rtol=0, atol=1e-14)


def test_npz_contents_accepted(tmp_path):
    _, k = _controller()
    np.savez(tmp_path / "controller.npz", **k.arrays())
    with np.load(tmp_path / "controller.npz") as z:
        assert DiscreteMap.of(z).shape == (k.n, k.B.shape[1], 1)


def test_bad_input_named(tmp_path):
    good = {"A": np.zeros((1, 1)), "B": np.ones((1, 1)), "C": np.ones((1, 1)),
            "D": np.zeros((1, 1)), "dt": 0.01}  # fmt: skip
    with pytest.raises(ModelError, match=r"^ctrl: has no matrix B"):
        export({k: v for k, v in good.items() if k != "B"}, tmp_path / "a")
    with pytest.raises(ModelError, match=r"^ctrl: inconsistent sizes"):
        export({**good, "C": np.ones((1, 2))}, tmp_path / "b")
    with pytest.raises(ModelError, match=r"^ctrl\.dt: must be a positive"):
        export({**good, "dt": -1}, tmp_path / "c")
    with pytest.raises(ModelError, match="exceed the export limit"):
        n = MAX_STATES + 1
        export({"A": np.zeros((n, n)), "B": np.ones((n, 1)), "C": np.ones((1, n)),
                "D": np.zeros((1, 1)), "dt": 0.01}, tmp_path / "d")  # fmt: skip
    (tmp_path / "file").write_text("x")
    with pytest.raises(WingromError, match=r"^out: file is a file"):
        export(good, tmp_path / "file")
    export(good, tmp_path / "e")
    with pytest.raises(WingromError, match=r"^out: e already holds wingrom_controller\.h"):
        export(good, tmp_path / "e")
    assert len(export(good, tmp_path / "e", force=True)) == len(C_FILES) + 1


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_unwritable_folder_named(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    good = {"A": [[0.0]], "B": [[1.0]], "C": [[1.0]], "D": [[0.0]], "dt": 0.01}
    with pytest.raises(WingromError, match=r"^out"):
        export(good, ro / "sub")


def test_schedule_one_folder_per_airspeed(tmp_path):
    good = {"A": [[0.5]], "B": [[1.0]], "C": [[2.0]], "D": [[0.0]], "dt": 0.01}
    written = export_schedule({69.5841: good, 83.5: good}, tmp_path)
    assert sorted(p.parent.name for ps in written.values() for p in ps[:1]) == [
        "V_69.58",
        "V_83.50",
    ]
    assert all(len(ps) == len(C_FILES) + 1 for ps in written.values())


def test_schedule_bad_input_named_and_nothing_written(tmp_path):
    good = {"A": [[0.5]], "B": [[1.0]], "C": [[2.0]], "D": [[0.0]], "dt": 0.01}
    with pytest.raises(WingromError, match=r"^schedule: a schedule needs at least two airspeeds"):
        export_schedule({70.0: good}, tmp_path / "one")
    n = MAX_STATES + 1
    big = {"A": np.zeros((n, n)), "B": np.ones((n, 1)), "C": np.ones((1, n)),
           "D": np.zeros((1, 1)), "dt": 0.01}  # fmt: skip
    with pytest.raises(ModelError, match=r"^schedule\[80\]: .* exceed the export limit"):
        export_schedule({70.0: good, 80.0: big}, tmp_path / "big")
    with pytest.raises(WingromError, match=r"^schedule: airspeeds 70 and 70.001 m/s share"):
        export_schedule({70.0: good, 70.001: good}, tmp_path / "close")
    (tmp_path / "file").write_text("x")
    with pytest.raises(WingromError, match=r"^schedule: file is a file"):
        export_schedule({70.0: good, 80.0: good}, tmp_path / "file")
    with pytest.raises(WingromError, match=r"^schedule: cannot create the folder sub"):
        export_schedule({70.0: good, 80.0: good}, tmp_path / "file" / "sub")
    assert not any((tmp_path / d).exists() for d in ("one", "big", "close"))
