"""A discrete controller written for a real-time target: dependency-free C99 and a ``.mat`` file.

The exported map is exactly the one :class:`~wingrom.suppression.design.Controller` applies and
``controller.npz`` stores, sign included: for each frame ``k`` with measurement ``y_k``

    u_k = feedback_sign * (C xc_k + D y_k),      xc_{k+1} = A xc_k + B y_k,

first the output of the frame, then the state update (``xc_0 = 0`` after a reset). With the
controllers of :func:`~wingrom.suppression.design.lqg` (``D = 0``) the command of frame ``k``
uses the frames up to ``k - 1`` only: one frame of computational delay.

The C code has fixed-size arrays, no allocation and no function of the C library at all (only
multiplications and additions), so it compiles for a bare-metal target as well as a desktop.
The coefficients are printed with 17 significant digits (double) or 9 (float), which round-trips
every IEEE value exactly. Both variants run in the real Schur basis of the balanced ``A`` in
increment form (``xc+ = xc + (T - I) xc + B' y``, ``u = C' xc``; the same input-output map as
the saved realisation): coefficients of a slow pole ``a`` near 1 would otherwise change the
low-frequency gain by ``eps / (1 - a)``, and an ill-conditioned saved realisation loses
digits in its own arithmetic (on the wing's controllers, up to 7e-12 over 10,000 frames in
double where this form, transformed in extended precision, stays within 3e-13). The float
variant uses float operations only but holds the state and the coefficients as pairs of
floats ``hi + lo`` (double-float arithmetic by error-free transformations, about 44
significant bits): plain float arithmetic reaches 3e-4 of the output of the wing's lightly
damped controllers over 10,000 frames, the pairs keep it at the final rounding of ``u``
(below 5e-8). It needs a compiler that neither reassociates nor contracts float
expressions (no ``-ffast-math``; its header says so). A
measurement the camera lost must be replaced by the caller (for example by the prediction
``H xc``); the Python controller's re-solved gains for subsets of markers are not part of
the exported map.

References
----------
ISO/IEC 9899:1999 (C99), Sec. 5.2.4.2.2 (``DBL_DECIMAL_DIG`` = 17, ``FLT_DECIMAL_DIG`` = 9,
``FLT_EVAL_METHOD``).

T. J. Dekker, "A floating-point technique for extending the available precision",
Numer. Math. 18 (1971) 224-242 (the split and the exact product).

T. Ogita, S. M. Rump, S. Oishi, "Accurate sum and dot product", SIAM J. Sci. Comput. 26
(2005) 1955-1988 (TwoSum and the compensated dot product Dot2).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import scipy.io
import scipy.linalg as sla

from .. import files
from ..checks import real_matrix
from ..errors import ModelError, WingromError

#: Largest controller written: states, and coefficients in all four matrices. A real-time
#: computer beside the camera runs a reduced controller; a bigger one is a mistake upstream.
MAX_STATES = 1000
MAX_COEFFICIENTS = 1 << 20

#: The file names of :func:`export`; the float variant has its own files and prefix.
C_FILES = (
    "wingrom_controller.h",
    "wingrom_controller.c",
    "wingrom_controller_f.h",
    "wingrom_controller_f.c",
)
MAT_FILE = "wingrom_controller.mat"


@dataclass(frozen=True)
class DiscreteMap:
    """The four matrices, sample period, sign and signal names of an exported controller.

    Attributes
    ----------
    A, B, C, D : ndarray
        ``xc+ = A xc + B y``, ``u = sign (C xc + D y)``.
    dt : float
        Sample period, s.
    feedback_sign : int
        ``+1`` or ``-1``.
    input_names, output_names : tuple of str
        Measurements read, commands written.

    Examples
    --------
    >>> m = DiscreteMap.of({"A": np.eye(1) * 0.5, "B": np.ones((1, 2)), "C": np.ones((1, 1)),
    ...                     "D": np.zeros((1, 2)), "dt": 0.002, "feedback_sign": 1,
    ...                     "input_names": ["y1", "y2"], "output_names": ["u"]})
    >>> m.shape
    (1, 2, 1)
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float
    feedback_sign: int
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(nx, ny, nu)``: states, measurements, commands.

        Returns
        -------
        tuple of int
            The sizes the C header defines.

        Examples
        --------
        >>> DiscreteMap.of({"A": np.zeros((2, 2)), "B": np.zeros((2, 3)), "C": np.zeros((1, 2)),
        ...                 "D": np.zeros((1, 3)), "dt": 0.01}).shape
        (2, 3, 1)
        """
        return self.A.shape[0], self.B.shape[1], self.C.shape[0]

    @classmethod
    def of(cls, ctrl: Any, name: str = "ctrl") -> DiscreteMap:
        """Validate a controller (or the mapping ``controller.npz`` holds) into a map.

        Parameters
        ----------
        ctrl : Controller or mapping
            Anything with ``A, B, C, D, dt`` (attributes or keys), optionally
            ``feedback_sign`` and ``input_names``/``output_names``.
        name : str
            Argument name used in errors.

        Returns
        -------
        DiscreteMap
            The checked map.

        Raises
        ------
        ModelError
            If a matrix is missing, not finite, of inconsistent size, or larger than
            :data:`MAX_STATES` / :data:`MAX_COEFFICIENTS`.

        Examples
        --------
        >>> DiscreteMap.of({"A": np.zeros((1, 1)), "B": np.ones((1, 1)), "C": np.ones((1, 1)),
        ...                 "D": np.zeros((1, 1)), "dt": 0.01}).feedback_sign
        1
        """
        get = ctrl.get if isinstance(ctrl, dict) else lambda k, d=None: getattr(ctrl, k, d)
        if hasattr(ctrl, "files") and not isinstance(ctrl, dict):  # an open NpzFile
            get = lambda k, d=None: ctrl[k] if k in ctrl.files else d  # noqa: E731
        mats = {}
        for key in "ABCD":
            value = get(key)
            if value is None:
                raise ModelError(
                    f"{name}: has no matrix {key}; pass a Controller or the "
                    "contents of controller.npz"
                )
            mats[key] = real_matrix(value, f"{name}.{key}")
        A, B, C, D = (mats[k] for k in "ABCD")
        nx = A.shape[0]
        if (
            A.shape != (nx, nx)
            or B.shape[0] != nx
            or C.shape[1] != nx
            or D.shape
            != (
                C.shape[0],
                B.shape[1],
            )
        ):
            raise ModelError(
                f"{name}: inconsistent sizes A {A.shape}, B {B.shape}, C {C.shape}, D {D.shape}"
                "; expected A (n, n), B (n, ny), C (nu, n), D (nu, ny)"
            )
        ny, nu = B.shape[1], C.shape[0]
        if min(ny, nu) < 1:
            raise ModelError(f"{name}: needs at least one measurement and one command")
        coefficients = (nx + nu) * (nx + ny)
        if nx > MAX_STATES or coefficients > MAX_COEFFICIENTS:
            raise ModelError(
                f"{name}: {nx} states and {coefficients} coefficients exceed the export limit "
                f"({MAX_STATES} states, {MAX_COEFFICIENTS} coefficients); export a reduced "
                "controller (a smaller design order)"
            )
        dt_raw = get("dt")
        try:
            dt = float(np.asarray(dt_raw))
        except (TypeError, ValueError):
            dt = float("nan")
        if not np.isfinite(dt) or dt <= 0:
            raise ModelError(
                f"{name}.dt: must be a positive sample period in seconds, got {dt_raw!r}"
            )
        sign = int(np.asarray(get("feedback_sign", 1)))
        if sign not in (1, -1):
            raise ModelError(f"{name}.feedback_sign: must be +1 or -1, got {sign}")
        ins = get("input_names")
        outs = get("output_names")
        ins = tuple(str(s) for s in ins) if ins is not None else tuple(f"y{i}" for i in range(ny))
        outs = (
            tuple(str(s) for s in outs) if outs is not None else tuple(f"u{i}" for i in range(nu))
        )
        if len(ins) != ny or len(outs) != nu:
            raise ModelError(
                f"{name}: {len(ins)} input and {len(outs)} output names for "
                f"{ny} measurements and {nu} commands"
            )
        return cls(A, B, C, D, dt, sign, ins, outs)

    def simulate(self, y: np.ndarray) -> np.ndarray:
        """Run the map from rest over a measurement record, as the C code does.

        Parameters
        ----------
        y : ndarray, shape (N, ny)
            One row of measurements per frame (all present).

        Returns
        -------
        ndarray, shape (N, nu)
            The command of every frame, sign applied.

        Raises
        ------
        ModelError
            If ``y`` has the wrong width or missing entries.

        Examples
        --------
        >>> m = DiscreteMap.of({"A": np.eye(1) * 0.5, "B": np.ones((1, 1)),
        ...                     "C": np.ones((1, 1)), "D": np.zeros((1, 1)), "dt": 0.01})
        >>> m.simulate(np.ones((3, 1))).ravel().tolist()
        [0.0, 1.0, 1.5]
        """
        y = real_matrix(y, "y")
        if y.shape[1] != self.B.shape[1]:
            raise ModelError(
                f"y: has {y.shape[1]} columns, the controller reads {self.B.shape[1]} measurements"
            )
        x = np.zeros(self.A.shape[0])
        u = np.empty((y.shape[0], self.C.shape[0]))
        for k, yk in enumerate(y):
            u[k] = self.feedback_sign * (self.C @ x + self.D @ yk)
            x = self.A @ x + self.B @ yk
        return u


def _c_array(name: str, M: np.ndarray, ctype: str, digits: int, suffix: str) -> str:
    rows = []
    for row in np.atleast_2d(M):
        vals = ", ".join(f"{float(v):.{digits}e}{suffix}" for v in row)
        rows.append("    {" + vals + "}")
    r, c = np.atleast_2d(M).shape
    return f"static const {ctype} {name}[{r}][{c}] = {{\n" + ",\n".join(rows) + "\n};\n"


def _realisation(m: DiscreteMap, dtype: type) -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    """``(T - I, B', C')``: the real Schur basis of the balanced ``A``, increment form.

    ``x+ = x + (T - I) x + B' y``: a slow pole ``a`` near 1 is stored as ``a - 1`` to full
    relative precision (stored as ``a``, its rounding alone moves the low-frequency gain
    by ``eps / (1 - a)``). The diagonal balancing ``A_bal = S^-1 A S`` uses powers of two
    (exact). The orthogonal factor ``Z`` of ``A_bal``'s real Schur form is then applied in
    extended precision (``numpy.longdouble``; ``Z^-1`` by one Newton step from ``Z'``):
    ``T = Z^-1 A_bal Z``, ``B' = Z^-1 S^-1 B``, ``C' = C S Z``, rounded once to ``dtype``,
    so the exported map differs from the saved one by that final rounding only (LAPACK's
    own ``T``, computed in double, perturbs the map by ``eps |A|``: up to 1.4e-11 over
    10,000 frames on the wing's controllers, against < 3e-13 this way).
    """
    ld = np.longdouble
    Ab, (s, _) = sla.matrix_balance(m.A, permute=False, separate=True)
    _, Z = sla.schur(Ab, output="real")
    n = Z.shape[0]
    Zl = Z.astype(ld)
    Zi = Zl.T @ (2 * np.eye(n, dtype=ld) - Zl @ Zl.T)
    T = Zi @ Ab.astype(ld) @ Zl
    B = Zi @ (m.B / s[:, None]).astype(ld)
    C = (m.C * s[None, :]).astype(ld) @ Zl
    A = T - np.eye(n, dtype=ld)
    basis = "real Schur basis of the balanced A, x = Z' S^-1 x_saved"
    if dtype is np.longdouble:
        return A, B, C, basis
    return A.astype(dtype), B.astype(dtype), C.astype(dtype), basis


def _float_pair(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(h1, h2, lo)`` in float32: ``hi = h1 + h2`` (Veltkamp's split) and ``hi + lo = M``.

    ``hi + lo`` equals ``M`` to about ``2^-48`` relative; ``h1`` and ``h2`` have 12
    significant bits each, the split the C code's products would otherwise compute for
    every coefficient in every frame (the same float operations as its ``split``).
    """
    hi = M.astype(np.float32)
    lo = (M - hi.astype(M.dtype)).astype(np.float32)
    c = np.float32(4097.0) * hi
    h1 = c - (c - hi)
    return h1, hi - h1, lo


_FLOAT_KERNELS = """
/* Error-free transformations (Knuth's TwoSum, Veltkamp's split, Dekker's product): each
 * gives a float result and its exact rounding error, so a pair hi + lo carries about 48
 * significant bits in float arithmetic alone. A coefficient is stored as its split hi
 * (a1 + a2, 12 bits each) and lo; an operand b as its split (b1 + b2) and lo. */
static void two_sum(float a, float b, float *s, float *e)
{
    float t = a + b;
    float v = t - a;
    *e = (a - (t - v)) + (b - v);
    *s = t;
}

static void split(float a, float *h, float *l)
{
    float c = 4097.0f * a; /* 2^12 + 1 */
    float t = c - (c - a);
    *h = t;
    *l = a - t;
}

/* (sh + sl) += (a1 + a2 + al) (b1 + b2 + bl), compensated dot product (Dot2): sh takes
 * the rounded sum, sl every rounding error; renormalise once at the end with two_sum. */
static void mac(float *sh, float *sl, float a1, float a2, float al,
                float b1, float b2, float bl)
{
    float a = a1 + a2, b = b1 + b2; /* exact */
    float p = a * b;
    float e = ((a1 * b1 - p) + a1 * b2 + a2 * b1) + a2 * b2; /* p + e = a b exactly */
    float t;
    e += a * bl + al * b;
    two_sum(*sh, p, sh, &t);
    *sl += t + e;
}
"""


def _c_sources_float(m: DiscreteMap, prefix: str) -> tuple[str, str]:
    """Float C in double-float arithmetic: state and coefficients as pairs ``hi + lo``.

    Single-precision coefficients alone move the wing's controllers by up to 6.5e-6 of
    their output, and single-precision state arithmetic in their lightly damped recursion
    (poles of modulus about 0.995) by up to 3e-4 over 10,000 frames; pairs of floats
    (error-free transformations) keep both near ``2^-44`` while using float operations
    only.
    """
    A, B, C, basis = _realisation(m, np.longdouble)
    pairs = {"A": _float_pair(A), "B": _float_pair(B), "C": _float_pair(C)}
    pairs["D"] = _float_pair(m.D.astype(np.longdouble))
    nx, ny, nu = m.shape
    guard = prefix.upper() + "_H"
    names_in = "\n".join(f" *   y[{i}] {s}" for i, s in enumerate(m.input_names))
    names_out = "\n".join(f" *   u[{i}] {s}" for i, s in enumerate(m.output_names))
    header = f"""/* {prefix}.h: discrete controller, float arithmetic, generated by wingrom.
 *
 * Each frame: {prefix}_step(y, u) writes the command u of this frame from the
 * measurement y, then updates the state:
 *   u = ({m.feedback_sign:+d}) * (C x + D y);   x = x + (A x + B y).
 * Call {prefix}_reset() once before the first frame (x = 0).
 * Sample period {m.dt!r} s. Every entry of y must be present (no NaN).
 * Realisation: {basis}, increment form x = x + (A x + B y) with A = A_basis - I
 * (the same input-output map as the saved controller).
 *
 * Arithmetic: float operations only, the state and every coefficient held as a pair of
 * floats hi + lo (double-float, error-free transformations of Knuth and Dekker), about
 * 44 significant bits; u is rounded to float once. The compiler must evaluate float
 * expressions in float (FLT_EVAL_METHOD == 0, checked) and must not reassociate or
 * contract them: no -ffast-math, no -funsafe-math-optimizations, -ffp-contract=off.
 *
 * Measurements:
{names_in}
 * Commands:
{names_out}
 */
#ifndef {guard}
#define {guard}

#define WINGROM_NX {nx}
#define WINGROM_NY {ny}
#define WINGROM_NU {nu}

void {prefix}_reset(void);
void {prefix}_step(const float y[WINGROM_NY], float u[WINGROM_NU]);

#endif
"""
    arrays = "".join(
        _c_array(f"{key}_{part}", X, "float", 8, "f")
        for key, split in pairs.items()
        for part, X in zip(("h1", "h2", "lo"), split, strict=True)
    )
    sign = "" if m.feedback_sign > 0 else "-"
    source = f"""/* {prefix}.c: generated by wingrom; see {prefix}.h. C99, no allocation. */
#include <float.h>
#include "{prefix}.h"

#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
#error "{prefix}.c needs float expressions evaluated in float (FLT_EVAL_METHOD == 0)"
#endif

{arrays}
static float x_hi[WINGROM_NX], x_lo[WINGROM_NX];
{_FLOAT_KERNELS}
void {prefix}_reset(void)
{{
    int i;
    for (i = 0; i < WINGROM_NX; ++i) {{
        x_hi[i] = 0;
        x_lo[i] = 0;
    }}
}}

void {prefix}_step(const float y[WINGROM_NY], float u[WINGROM_NU])
{{
    float xn_hi[WINGROM_NX], xn_lo[WINGROM_NX];
    float x1[WINGROM_NX], x2[WINGROM_NX], y1[WINGROM_NY], y2[WINGROM_NY];
    float sh, sl;
    int i, j;
    for (j = 0; j < WINGROM_NX; ++j) {{
        split(x_hi[j], &x1[j], &x2[j]);
    }}
    for (j = 0; j < WINGROM_NY; ++j) {{
        split(y[j], &y1[j], &y2[j]);
    }}
    for (i = 0; i < WINGROM_NU; ++i) {{
        sh = 0;
        sl = 0;
        for (j = 0; j < WINGROM_NX; ++j) {{
            mac(&sh, &sl, C_h1[i][j], C_h2[i][j], C_lo[i][j], x1[j], x2[j], x_lo[j]);
        }}
        for (j = 0; j < WINGROM_NY; ++j) {{
            mac(&sh, &sl, D_h1[i][j], D_h2[i][j], D_lo[i][j], y1[j], y2[j], 0.0f);
        }}
        u[i] = {sign}(sh + sl);
    }}
    for (i = 0; i < WINGROM_NX; ++i) {{
        sh = x_hi[i];
        sl = x_lo[i];
        for (j = 0; j < WINGROM_NX; ++j) {{
            mac(&sh, &sl, A_h1[i][j], A_h2[i][j], A_lo[i][j], x1[j], x2[j], x_lo[j]);
        }}
        for (j = 0; j < WINGROM_NY; ++j) {{
            mac(&sh, &sl, B_h1[i][j], B_h2[i][j], B_lo[i][j], y1[j], y2[j], 0.0f);
        }}
        two_sum(sh, sl, &xn_hi[i], &xn_lo[i]);
    }}
    for (i = 0; i < WINGROM_NX; ++i) {{
        x_hi[i] = xn_hi[i];
        x_lo[i] = xn_lo[i];
    }}
}}
"""
    return header, source


def _c_sources(m: DiscreteMap, ctype: str, prefix: str) -> tuple[str, str]:
    float32 = ctype == "float"
    if float32:
        return _c_sources_float(m, prefix)
    digits, suffix = (8, "f") if float32 else (16, "")  # %.{d}e gives d+1 significant digits
    A, B, C, basis = _realisation(m, np.float32 if float32 else np.float64)
    D = m.D.astype(np.float32) if float32 else m.D
    nx, ny, nu = m.shape
    guard = prefix.upper() + "_H"
    realization = (
        f"\n * Realisation: {basis}, increment form x = x + (A x + B y) with A = A_basis - I"
        "\n * (the same input-output map as the saved controller)."
    )
    names_in = "\n".join(f" *   y[{i}] {s}" for i, s in enumerate(m.input_names))
    names_out = "\n".join(f" *   u[{i}] {s}" for i, s in enumerate(m.output_names))
    header = f"""/* {prefix}.h: discrete controller, {ctype} arithmetic, generated by wingrom.
 *
 * Each frame: {prefix}_step(y, u) writes the command u of this frame from the
 * measurement y, then updates the state:
 *   u = ({m.feedback_sign:+d}) * (C x + D y);   x = x + (A x + B y).
 * Call {prefix}_reset() once before the first frame (x = 0).
 * Sample period {m.dt!r} s. Every entry of y must be present (no NaN).{realization}
 *
 * Measurements:
{names_in}
 * Commands:
{names_out}
 */
#ifndef {guard}
#define {guard}

#define WINGROM_NX {nx}
#define WINGROM_NY {ny}
#define WINGROM_NU {nu}

void {prefix}_reset(void);
void {prefix}_step(const {ctype} y[WINGROM_NY], {ctype} u[WINGROM_NU]);

#endif
"""
    arrays = "".join(
        _c_array(n, X, ctype, digits, suffix) for n, X in (("A", A), ("B", B), ("C", C), ("D", D))
    )
    source = f"""/* {prefix}.c: generated by wingrom; see {prefix}.h. C99, no allocation. */
#include "{prefix}.h"

{arrays}
static {ctype} x[WINGROM_NX];

void {prefix}_reset(void)
{{
    int i;
    for (i = 0; i < WINGROM_NX; ++i) {{
        x[i] = 0;
    }}
}}

void {prefix}_step(const {ctype} y[WINGROM_NY], {ctype} u[WINGROM_NU])
{{
    {ctype} xn[WINGROM_NX];
    {ctype} acc;
    int i, j;
    for (i = 0; i < WINGROM_NU; ++i) {{
        acc = 0;
        for (j = 0; j < WINGROM_NX; ++j) {{
            acc += C[i][j] * x[j];
        }}
        for (j = 0; j < WINGROM_NY; ++j) {{
            acc += D[i][j] * y[j];
        }}
        u[i] = {"" if m.feedback_sign > 0 else "-"}acc;
    }}
    for (i = 0; i < WINGROM_NX; ++i) {{
        acc = 0;
        for (j = 0; j < WINGROM_NX; ++j) {{
            acc += A[i][j] * x[j];
        }}
        for (j = 0; j < WINGROM_NY; ++j) {{
            acc += B[i][j] * y[j];
        }}
        xn[i] = x[i] + acc;
    }}
    for (i = 0; i < WINGROM_NX; ++i) {{
        x[i] = xn[i];
    }}
}}
"""
    return header, source


def export(ctrl: Any, out: str | Path, *, force: bool = False, name: str = "ctrl") -> list[Path]:
    """Write a discrete controller as C99 (double and float) and as a ``.mat`` file.

    Parameters
    ----------
    ctrl : Controller or mapping
        The controller (or the contents of a saved ``controller.npz``).
    out : str or path-like
        Folder to write into; created if missing.
    force : bool
        Replace files of the same names already in ``out``.
    name : str
        Argument name used in errors.

    Returns
    -------
    list of Path
        The files written: :data:`C_FILES` and :data:`MAT_FILE`.

    Raises
    ------
    ModelError
        If the controller is not a valid discrete map (see :meth:`DiscreteMap.of`).
    WingromError
        If ``out`` cannot be written, or holds a file of the same name and ``force`` is
        false.

    Examples
    --------
    >>> import tempfile
    >>> c = {"A": np.eye(2) * 0.5, "B": np.ones((2, 1)), "C": np.ones((1, 2)),
    ...      "D": np.zeros((1, 1)), "dt": 0.002}
    >>> [p.name for p in export(c, tempfile.mkdtemp())][-1]
    'wingrom_controller.mat'
    """
    m = DiscreteMap.of(ctrl, name)
    folder = Path(out)
    if folder.exists() and not folder.is_dir():
        raise WingromError(f"out: {folder.name} is a file, not a folder; pass a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WingromError(
            f"out: cannot create the folder {folder.name} ({exc.strerror}); pass a writable folder"
        ) from None
    targets = [folder / f for f in (*C_FILES, MAT_FILE)]
    existing = [p.name for p in targets if p.exists()]
    if existing and not force:
        raise WingromError(
            f"out: {folder.name} already holds {', '.join(existing)}; pass another folder or "
            "force=True (--force) to replace them"
        )
    written = []
    for ctype, prefix in (("double", "wingrom_controller"), ("float", "wingrom_controller_f")):
        header, source = _c_sources(m, ctype, prefix)
        written.append(files.write_text(folder / f"{prefix}.h", header, name="out"))
        written.append(files.write_text(folder / f"{prefix}.c", source, name="out"))
    mat = {
        "A": m.A,
        "B": m.B,
        "C": m.C,
        "D": m.D,
        "dt": m.dt,
        "feedback_sign": float(m.feedback_sign),
        "input_names": np.array(m.input_names, dtype=object),
        "output_names": np.array(m.output_names, dtype=object),
    }
    written.append(
        files.write_with(
            folder / MAT_FILE, lambda fh: scipy.io.savemat(fh, mat, oned_as="column"), name="out"
        )
    )
    return written


def schedule_folder(V: float) -> str:
    """The subfolder name of one airspeed of an exported schedule.

    Parameters
    ----------
    V : float
        Airspeed, m/s.

    Returns
    -------
    str
        ``V_<airspeed to 0.01 m/s>``.

    Examples
    --------
    >>> schedule_folder(69.5841)
    'V_69.58'
    """
    return f"V_{float(V):.2f}"


def export_schedule(
    controllers: Mapping[float, Any],
    out: str | Path,
    *,
    force: bool = False,
    name: str = "schedule",
) -> dict[float, list[Path]]:
    """Write each controller of a schedule with :func:`export` in its airspeed's subfolder.

    Every controller is checked before anything is written, so a bad one leaves no
    partial schedule behind. The target selects the controller by its measured airspeed
    (the schedule of ``wingrom suppress`` is stated in its ``suppression.json``).

    Parameters
    ----------
    controllers : mapping of float to Controller or mapping
        Airspeed (m/s) to the controller applied there; at least two airspeeds.
    out : str or path-like
        Folder receiving one subfolder :func:`schedule_folder` per airspeed.
    force : bool
        Replace files of the same names already there.
    name : str
        Argument name used in errors.

    Returns
    -------
    dict of float to list of Path
        The files written per airspeed.

    Raises
    ------
    WingromError
        For fewer than two airspeeds, two airspeeds in the same subfolder, or an
        unwritable folder.
    ModelError
        If a controller is not a valid discrete map or exceeds the export limit.

    Examples
    --------
    >>> import tempfile
    >>> c = {"A": np.eye(2) * 0.5, "B": np.ones((2, 1)), "C": np.ones((1, 2)),
    ...      "D": np.zeros((1, 1)), "dt": 0.002}
    >>> sorted(export_schedule({50.0: c, 60.0: c}, tempfile.mkdtemp()))
    [50.0, 60.0]
    """
    if len(controllers) < 2:
        raise WingromError(
            f"{name}: a schedule needs at least two airspeeds, got {len(controllers)}; "
            "export a single controller with export() or add airspeeds"
        )
    folders: dict[str, float] = {}
    for V, ctrl in controllers.items():
        sub = schedule_folder(V)
        if sub in folders:
            raise WingromError(
                f"{name}: airspeeds {folders[sub]:g} and {V:g} m/s share the folder {sub}; "
                "space the airspeeds at least 0.01 m/s apart"
            )
        folders[sub] = V
        DiscreteMap.of(ctrl, f"{name}[{V:g}]")
    folder = Path(out)
    if folder.exists() and not folder.is_dir():
        raise WingromError(f"{name}: {folder.name} is a file, not a folder; pass a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WingromError(
            f"{name}: cannot create the folder {folder.name} ({exc.strerror}); "
            "pass a writable folder"
        ) from None
    return {
        V: export(ctrl, folder / schedule_folder(V), force=force, name=f"{name}[{V:g}]")
        for V, ctrl in controllers.items()
    }
