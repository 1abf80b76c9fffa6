"""The state-space container and its file and python-control interchange.

``StateSpace`` follows python-control's conventions (``x' = A x + B u``,
``y = C x + D u``; frequency responses shaped ``(p, m, len(w))``) but is a frozen
dataclass with read-only arrays, optional signal names, and a lazily computed
Schur form of ``A`` that every Gramian, ``S(omega)`` and frequency-response
computation reuses.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.io
import scipy.linalg as sla
import scipy.sparse as sp

from ._checks import real_matrix
from .errors import FileFormatError, NonFiniteError, ShapeError, WingromError

if TYPE_CHECKING:
    from .lyapunov import SchurForm


def _names(names: Sequence[str] | None, count: int, what: str, prefix: str) -> tuple[str, ...]:
    if names is None:
        return tuple(f"{prefix}{i}" for i in range(count))
    if isinstance(names, str):
        names = [names]
    names = tuple(str(n) for n in names)
    if len(names) != count:
        raise ShapeError(f"{what}: {len(names)} names given for {count} signals")
    if len(set(names)) != len(names):
        raise ShapeError(f"{what}: names must be unique")
    return names


@dataclass(frozen=True, eq=False)
class StateSpace:
    """A continuous-time LTI system ``x' = A x + B u, y = C x + D u``.

    Parameters
    ----------
    A, B, C : array_like
        Real matrices of shapes ``(n, n)``, ``(n, m)`` and ``(p, n)``; sparse input is
        densified. NaN, Inf and complex entries are rejected.
    D : array_like, optional
        Feed-through ``(p, m)``; zero when omitted.
    state_names, input_names, output_names : sequence of str, optional
        Signal names; default ``x0.., u0.., y0..``.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray | None = None
    state_names: tuple[str, ...] | None = None
    input_names: tuple[str, ...] | None = None
    output_names: tuple[str, ...] | None = None
    meta: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        A = real_matrix(self.A, "A")
        n = A.shape[0]
        if A.shape != (n, n):
            raise ShapeError(f"A: must be square, got shape {A.shape}")
        B = real_matrix(self.B, "B")
        if B.shape[0] != n:
            raise ShapeError(f"B: must have n={n} rows (A is {n}x{n}), got shape {B.shape}")
        C = real_matrix(self.C, "C")
        if C.shape[1] != n:
            raise ShapeError(f"C: must have n={n} columns (A is {n}x{n}), got shape {C.shape}")
        m, p = B.shape[1], C.shape[0]
        if self.D is None:
            D = np.zeros((p, m))
        else:
            D = real_matrix(self.D, "D")
            if D.shape != (p, m):
                raise ShapeError(f"D: must have shape (p, m) = ({p}, {m}), got {D.shape}")
        for name, arr in (("A", A), ("B", B), ("C", C), ("D", D)):
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "state_names", _names(self.state_names, n, "state_names", "x"))
        object.__setattr__(self, "input_names", _names(self.input_names, m, "input_names", "u"))
        object.__setattr__(self, "output_names", _names(self.output_names, p, "output_names", "y"))

    # ------------------------------------------------------------------ sizes
    @property
    def n(self) -> int:
        """Number of states."""
        return self.A.shape[0]

    @property
    def order(self) -> int:
        """Number of states (alias of :attr:`n`)."""
        return self.A.shape[0]

    @property
    def ninputs(self) -> int:
        return self.B.shape[1]

    @property
    def noutputs(self) -> int:
        return self.C.shape[0]

    def __repr__(self) -> str:
        return f"StateSpace(n={self.n}, inputs={self.ninputs}, outputs={self.noutputs})"

    # ------------------------------------------------------------ spectral data
    @cached_property
    def schur(self) -> SchurForm:
        """Real Schur form of ``A`` (computed once, reused by every solver)."""
        from .lyapunov import SchurForm

        return SchurForm.of(self.A)

    @cached_property
    def equilibrated(self) -> StateSpace:
        """Diagonally scaled copy with the same transfer function (SLICOT TB01ID, job 'A').

        Cached, so every reduction of this system shares one scaled copy and its Schur form.
        """
        import slycot

        if self.n == 0:
            return self
        _, A, B, C, _ = slycot.tb01id(
            self.n,
            self.ninputs,
            self.noutputs,
            0.0,
            self.A.copy(),
            self.B.copy(),
            self.C.copy(),
            job="A",
        )
        return StateSpace(
            A, B, C, self.D, input_names=self.input_names, output_names=self.output_names
        )

    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A``."""
        return self.schur.eigenvalues.copy()

    def is_stable(self) -> bool:
        """True when every eigenvalue of ``A`` has a strictly negative real part."""
        return bool(self.n == 0 or np.max(self.schur.eigenvalues.real) < 0)

    # ----------------------------------------------------------- evaluations
    def freqresp(self, w: Any) -> np.ndarray:
        """Frequency response ``G(j w)`` for angular frequencies ``w`` (rad/s).

        Returns a complex array of shape ``(p, m, len(w))`` (python-control's layout).
        Uses the triangular complex Schur form: ``O(n^2 m)`` per frequency.
        """
        w = np.atleast_1d(real_matrix(w, "w", ndim=1) if np.ndim(w) else np.array([float(w)]))
        return self.evaluate(1j * w)

    @cached_property
    def _complex_coordinates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(Tc, B~, C~)`` in the complex Schur basis, cached for repeated evaluations."""
        sf = self.schur
        T, Z = sf.complex_form
        return T, Z.conj().T @ (self.B / sf.d[:, None]), (self.C * sf.d) @ Z

    def evaluate(self, s: Any) -> np.ndarray:
        """Transfer matrix at complex points ``s``; shape ``(p, m, len(s))``."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        if not np.all(np.isfinite(s)):
            raise NonFiniteError("s: frequencies must be finite")
        p, m = self.noutputs, self.ninputs
        out = np.empty((p, m, s.size), dtype=complex)
        if self.n == 0:
            out[:] = self.D[:, :, None]
            return out
        T, Bt, Ct = self._complex_coordinates
        M = np.asfortranarray(-T)  # s I - T, with only its diagonal rewritten per point
        diag = np.diag(T).copy()
        idx = np.arange(self.n)
        left = p < m  # solve with the smaller of C and B as right-hand side
        for k, sk in enumerate(s):
            M[idx, idx] = sk - diag
            if left:
                X = sla.solve_triangular(M, Ct.T, trans="T", check_finite=False)
                out[:, :, k] = X.T @ Bt + self.D
            else:
                X = sla.solve_triangular(M, Bt, check_finite=False)
                out[:, :, k] = Ct @ X + self.D
        return out

    def dcgain(self) -> np.ndarray:
        """Static gain ``D - C A^{-1} B`` (raises if ``A`` is singular)."""
        if self.n == 0:
            return self.D.copy()
        try:
            lu = sla.lu_factor(self.A, check_finite=False)
        except sla.LinAlgError as exc:  # pragma: no cover - lu_factor warns instead
            raise WingromError("A: is singular, the DC gain is undefined") from exc
        if np.min(np.abs(np.diag(lu[0]))) == 0:
            raise WingromError("A: is singular, the DC gain is undefined")
        return self.D - self.C @ sla.lu_solve(lu, self.B, check_finite=False)

    # ------------------------------------------------------------ selection
    def select(
        self, outputs: Sequence[str | int] | None = None, inputs: Sequence[str | int] | None = None
    ) -> StateSpace:
        """Sub-system with the given outputs and inputs (by name or index)."""
        oi = _indices(outputs, self.output_names, "outputs")
        ii = _indices(inputs, self.input_names, "inputs")
        return StateSpace(
            self.A,
            self.B[:, ii],
            self.C[oi, :],
            self.D[np.ix_(oi, ii)],
            state_names=self.state_names,
            input_names=[self.input_names[i] for i in ii],
            output_names=[self.output_names[i] for i in oi],
        )

    def transform(self, T: np.ndarray, Tinv: np.ndarray | None = None) -> StateSpace:
        """Similar system with new state ``x = T z``."""
        T = real_matrix(T, "T")
        if Tinv is None:
            Tinv = sla.inv(T)
        return StateSpace(Tinv @ self.A @ T, Tinv @ self.B, self.C @ T, self.D)

    def __sub__(self, other: StateSpace) -> StateSpace:
        """Error system ``G - H`` (parallel connection, states of ``G`` first)."""
        if not isinstance(other, StateSpace):
            return NotImplemented
        if (other.ninputs, other.noutputs) != (self.ninputs, self.noutputs):
            raise ShapeError(
                f"other: has {other.noutputs}x{other.ninputs} channels, expected "
                f"{self.noutputs}x{self.ninputs}"
            )
        A = sla.block_diag(self.A, other.A)
        return StateSpace(
            A, np.vstack([self.B, other.B]), np.hstack([self.C, -other.C]), self.D - other.D
        )

    # -------------------------------------------------------------- interop
    def to_control(self) -> Any:
        """Return a ``control.StateSpace`` (python-control must be installed)."""
        import control

        return control.ss(
            np.array(self.A),
            np.array(self.B),
            np.array(self.C),
            np.array(self.D),
            inputs=list(self.input_names),
            outputs=list(self.output_names),
            states=list(self.state_names),
        )

    @classmethod
    def from_control(cls, sys: Any) -> StateSpace:
        """Build from a python-control ``StateSpace`` (continuous time only)."""
        dt = getattr(sys, "dt", 0)
        if dt not in (0, None):
            raise WingromError(f"sys: is discrete-time (dt={dt}); wingrom needs continuous time")
        if not hasattr(sys, "A"):
            raise WingromError("sys: expected a control.StateSpace (use control.ss(tf) first)")
        kwargs: dict[str, Any] = {}
        for attr, key in (
            ("input_labels", "input_names"),
            ("output_labels", "output_names"),
            ("state_labels", "state_names"),
        ):
            labels = getattr(sys, attr, None)
            if labels is not None:
                kwargs[key] = list(labels)
        return cls(sys.A, sys.B, sys.C, sys.D, **kwargs)

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write to ``.npz`` or MATLAB ``.mat`` (variables ``A, B, C, D``; names kept)."""
        path = Path(path)
        data = {
            "A": np.asarray(self.A),
            "B": np.asarray(self.B),
            "C": np.asarray(self.C),
            "D": np.asarray(self.D),
            "state_names": np.array(self.state_names, dtype=str),
            "input_names": np.array(self.input_names, dtype=str),
            "output_names": np.array(self.output_names, dtype=str),
        }
        suffix = path.suffix.lower()
        if suffix == ".npz":
            np.savez(path, **data)
        elif suffix == ".mat":
            scipy.io.savemat(path, data)
        else:
            raise FileFormatError(f"path: unknown extension {suffix!r}; use .npz or .mat")


def _indices(sel: Sequence[str | int] | None, names: tuple[str, ...], what: str) -> list[int]:
    if sel is None:
        return list(range(len(names)))
    if isinstance(sel, (str, int, np.integer)):
        sel = [sel]
    out = []
    for s in sel:
        if isinstance(s, (int, np.integer)):
            if not 0 <= int(s) < len(names):
                raise WingromError(f"{what}: index {s} out of range 0..{len(names) - 1}")
            out.append(int(s))
        else:
            try:
                out.append(names.index(str(s)))
            except ValueError:
                shown = ", ".join(names[:8]) + (", ..." if len(names) > 8 else "")
                raise WingromError(f"{what}: no signal named {s!r}; known: {shown}") from None
    return out


def _as_dense(x: Any) -> np.ndarray:
    return x.toarray() if sp.issparse(x) else np.asarray(x)


def load(path: str | os.PathLike[str]) -> StateSpace:
    """Read a model from ``.npz`` or MATLAB ``.mat``.

    Variables ``A, B, C`` and optionally ``D`` (feed-through) and ``E`` (descriptor,
    must be nonsingular: the model is converted to ``E^{-1} A, E^{-1} B``). Second-order
    files with ``M, K`` (and damping ``D``, as in the SLICOT LF10 benchmark) become the
    first-order system with state ``[q; q']`` and output ``C q``. Sparse matrices and
    integer types are accepted.
    """
    path = Path(path)
    if not path.is_file():
        raise FileFormatError(f"path: no file at {str(path)!r}")
    suffix = path.suffix.lower()
    try:
        if suffix == ".npz":
            with np.load(path, allow_pickle=False) as f:
                data = {k: f[k] for k in f.files}
        elif suffix == ".mat":
            data = scipy.io.loadmat(path)
        else:
            raise FileFormatError(f"path: unknown extension {suffix!r}; use .npz or .mat")
    except FileFormatError:
        raise
    except Exception as exc:
        raise FileFormatError(f"path: {str(path)!r} could not be read ({exc})") from exc

    def names(key: str) -> list[str] | None:
        if key not in data:
            return None
        arr = np.asarray(data[key]).ravel()
        return [str(s).strip() for s in arr]

    if "M" in data and "K" in data and "A" not in data:
        M = real_matrix(_as_dense(data["M"]), f"{path.name}:M")
        K = real_matrix(_as_dense(data["K"]), f"{path.name}:K")
        Dmp = real_matrix(_as_dense(data.get("D", np.zeros_like(K))), f"{path.name}:D")
        Bq = real_matrix(_as_dense(data["B"]), f"{path.name}:B")
        Cq = real_matrix(_as_dense(data["C"]), f"{path.name}:C")
        nq = M.shape[0]
        lu = sla.lu_factor(M)
        A = np.block(
            [[np.zeros((nq, nq)), np.eye(nq)], [-sla.lu_solve(lu, K), -sla.lu_solve(lu, Dmp)]]
        )
        B = np.vstack([np.zeros_like(Bq), sla.lu_solve(lu, Bq)])
        C = np.hstack([Cq, np.zeros_like(Cq)])
        return StateSpace(A, B, C)
    missing = [k for k in ("A", "B", "C") if k not in data]
    if missing:
        raise FileFormatError(
            f"path: {path.name} lacks variable(s) {', '.join(missing)}; "
            "expected A, B, C [, D, E] (or M, K, B, C for second-order models)"
        )
    try:
        A = real_matrix(_as_dense(data["A"]), f"{path.name}:A")
        B = real_matrix(_as_dense(data["B"]), f"{path.name}:B")
        C = real_matrix(_as_dense(data["C"]), f"{path.name}:C")
        D = real_matrix(_as_dense(data["D"]), f"{path.name}:D") if "D" in data else None
    except WingromError as exc:
        raise FileFormatError(str(exc)) from exc
    if B.shape[0] != A.shape[0] and B.shape[1] == A.shape[0]:
        raise FileFormatError(f"path: {path.name}:B has shape {B.shape}, expected n rows")
    if "E" in data:
        E = real_matrix(_as_dense(data["E"]), f"{path.name}:E")
        with warnings.catch_warnings():  # singular E is reported below as our own error
            warnings.simplefilter("ignore", sla.LinAlgWarning)
            lu, piv = sla.lu_factor(E, check_finite=False)
        d = np.abs(np.diag(lu))
        if d.min() <= np.finfo(float).eps * max(d.max(), 1.0) * E.shape[0]:
            raise FileFormatError(
                f"path: {path.name}:E is singular (a descriptor/DAE model); wingrom handles "
                "only nonsingular E. Reduce the DAE to an ODE first."
            )
        A = sla.lu_solve((lu, piv), A)
        B = sla.lu_solve((lu, piv), B)
    return StateSpace(
        A,
        B,
        C,
        D,
        state_names=names("state_names"),
        input_names=names("input_names"),
        output_names=names("output_names"),
    )
