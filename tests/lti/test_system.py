"""StateSpace container, file I/O and python-control interchange."""

import numpy as np
import pytest
import scipy.io
import scipy.sparse as sp
from benchdata import bench_path

import wingrom as wr


def _toy():
    return wr.StateSpace([[-1.0, 2.0], [0.0, -3.0]], [[1.0], [1.0]], [[1.0, 0.0]], [[0.5]])


def test_freqresp_closed_form():
    sys = wr.StateSpace([[-2.0]], [[3.0]], [[4.0]], [[1.0]])
    w = np.array([0.0, 1.0, 10.0])
    np.testing.assert_allclose(sys.freqresp(w)[0, 0], 12.0 / (1j * w + 2.0) + 1.0, rtol=1e-14)


def test_dcgain_and_poles():
    sys = _toy()
    np.testing.assert_allclose(sys.dcgain(), sys.D - sys.C @ np.linalg.solve(sys.A, sys.B))
    np.testing.assert_allclose(np.sort(sys.poles().real), [-3.0, -1.0])
    assert sys.is_stable()


def test_arrays_are_read_only():
    sys = _toy()
    with pytest.raises(ValueError):
        sys.A[0, 0] = 1.0


@pytest.mark.parametrize("suffix", [".npz", ".mat"])
def test_save_load_roundtrip(tmp_path, suffix):
    sys = wr.StateSpace(
        _toy().A, _toy().B, _toy().C, _toy().D, output_names=["tip"], input_names=["gust"]
    )
    path = tmp_path / f"m{suffix}"
    sys.save(path)
    back = wr.load(path)
    for k in "ABCD":
        np.testing.assert_array_equal(getattr(back, k), getattr(sys, k))
    assert back.output_names == ("tip",) and back.input_names == ("gust",)


def test_load_sparse_and_uint8_benchmark():
    sys = wr.load(bench_path("building"))
    raw = scipy.io.loadmat(bench_path("building"))
    assert sp.issparse(raw["A"]) and raw["C"].dtype == np.uint8
    assert (sys.n, sys.ninputs, sys.noutputs) == (48, 1, 1)


def test_load_descriptor_and_second_order(tmp_path):
    rail = wr.load(bench_path("rail_1357"))
    raw = scipy.io.loadmat(bench_path("rail_1357"))
    s = 1j * 0.01
    E, A, B, C = (raw[k].toarray() if sp.issparse(raw[k]) else raw[k] for k in "EABC")
    ref = C @ np.linalg.solve(s * E - A, B)
    np.testing.assert_allclose(
        rail.evaluate([s])[:, :, 0], ref, rtol=1e-8, atol=1e-9 * np.abs(ref).max()
    )
    lf = wr.load(bench_path("LF10"))
    raw = scipy.io.loadmat(bench_path("LF10"))
    M, Dm, K, B, C = (
        raw[k].toarray() if sp.issparse(raw[k]) else np.asarray(raw[k], float) for k in "MDKBC"
    )
    ref = C @ np.linalg.solve(s**2 * M + s * Dm + K, B)
    np.testing.assert_allclose(lf.evaluate([s])[:, :, 0], ref, rtol=1e-8)
    with pytest.raises(wr.FileFormatError, match="singular"):
        wr.load(bench_path("peec"))


def test_control_roundtrip():
    control = pytest.importorskip("control")
    sys = _toy()
    c = sys.to_control()
    assert isinstance(c, control.StateSpace)
    back = wr.StateSpace.from_control(c)
    np.testing.assert_array_equal(back.A, sys.A)
    w = np.logspace(-1, 1, 7)
    np.testing.assert_allclose(sys.freqresp(w)[0, 0], np.ravel(c(1j * w)), rtol=1e-12)


def test_select_and_subtract():
    sys = wr.StateSpace(
        -np.eye(2), np.eye(2), np.eye(2), output_names=["a", "b"], input_names=["u", "v"]
    )
    sub = sys.select(outputs=["b"], inputs=["u"])
    assert sub.C.shape == (1, 2) and sub.output_names == ("b",)
    err = sys - sys
    assert np.max(np.abs(err.freqresp([0.0, 1.0]))) == 0.0


@pytest.mark.parametrize(
    "kwargs, err, name",
    [
        (dict(A=np.ones((2, 3)), B=np.ones((2, 1)), C=np.ones((1, 2))), wr.ShapeError, "A"),
        (dict(A=-np.eye(2), B=np.ones((3, 1)), C=np.ones((1, 2))), wr.ShapeError, "B"),
        (dict(A=-np.eye(2), B=np.ones((2, 1)), C=np.ones((1, 3))), wr.ShapeError, "C"),
        (
            dict(A=-np.eye(2), B=np.ones((2, 1)), C=np.ones((1, 2)), D=np.ones((2, 2))),
            wr.ShapeError,
            "D",
        ),
        (
            dict(A=np.array([[np.nan, 0], [0, -1]]), B=np.ones((2, 1)), C=np.ones((1, 2))),
            wr.NonFiniteError,
            "A",
        ),
        (
            dict(A=-np.eye(2), B=np.array([[np.inf], [1]]), C=np.ones((1, 2))),
            wr.NonFiniteError,
            "B",
        ),
        (
            dict(A=-np.eye(2) * (1 + 1j), B=np.ones((2, 1)), C=np.ones((1, 2))),
            wr.NonFiniteError,
            "A",
        ),
        (dict(A=[[1, 2], [3]], B=np.ones((2, 1)), C=np.ones((1, 2))), wr.ShapeError, "A"),
        (
            dict(A=-np.eye(2), B=np.ones((2, 1)), C=np.ones((1, 2)), output_names=["a", "b"]),
            wr.ShapeError,
            "output_names",
        ),
    ],
)
def test_constructor_errors(kwargs, err, name):
    with pytest.raises(err) as exc:
        wr.StateSpace(**kwargs)
    assert str(exc.value).startswith(name)


def test_file_errors(tmp_path):
    with pytest.raises(wr.FileFormatError, match="path"):
        wr.load(tmp_path / "missing.mat")
    bad = tmp_path / "bad.mat"
    bad.write_bytes(b"not a mat file")
    with pytest.raises(wr.FileFormatError, match="could not be read"):
        wr.load(bad)
    partial = tmp_path / "partial.npz"
    np.savez(partial, A=-np.eye(2))
    with pytest.raises(wr.FileFormatError, match="lacks"):
        wr.load(partial)
    with pytest.raises(wr.FileFormatError, match="extension"):
        _toy().save(tmp_path / "x.txt")
    with pytest.raises(wr.WingromError, match="outputs"):
        _toy().select(outputs=["nope"])
