"""The wing with flaps as the controller sees it: flap commands and one gust in, pixels out."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..aero.wing import Wing
from ..estimation.camera import Camera, camera_model
from ..lti.system import StateSpace


def camera_plant(
    wing: Wing,
    V: float,
    camera: Camera,
    marker_nodes: Sequence[int],
    *,
    rho: float = 1.225,
    zeta: float = 0.02,
    keep: Sequence[str] = ("root_bending", "tip_heave"),
) -> StateSpace:
    """FULL-order continuous plant: inputs ``[flap commands..., gust]``, outputs pixels first.

    The frozen vertical gust field reaches every section at once (the sum of the
    per-section gust columns). Outputs: ``u_k, v_k`` of the leading- and trailing-edge
    markers of ``marker_nodes`` (1-based), then ``keep``, then each flap's deflection,
    rate and aerodynamic hinge moment (``<flap>_hinge_moment``, N m, trailing edge down:
    the moment the air exerts on the flap; the actuator holds its negative plus the
    flap's inertia). The pixel outputs are offsets from ``meta["z0"]``, the pixels of the
    undeformed markers; ``meta["marker_base"]`` (their world positions, ``(nm, 3)``) and
    ``meta["marker_C"]``, ``meta["marker_D"]`` (their world displacements
    ``d = C x + D [commands; gust]``, three rows per marker) let a renderer draw the
    frames the camera sees.

    Parameters
    ----------
    wing : Wing
        A wing with flaps (:meth:`~wingrom.aero.wing.Wing.with_flaps`).
    V : float
        Airspeed (m/s).
    camera : Camera
        The camera.
    marker_nodes : sequence of int
        Nodes carrying the two edge markers each.
    rho : float
        Air density.
    zeta : float
        Modal structural damping ratio.
    keep : sequence of str
        Further outputs after the pixels.

    Returns
    -------
    StateSpace
        The plant; ``meta["n_pixels"]`` is the number of pixel outputs.

    Examples
    --------
    >>> from wingrom.aero.flaps import Flap
    >>> from wingrom.estimation.camera import default_camera
    >>> w = Wing.paper().with_flaps(Flap(sections=(12, 13)))
    >>> g = camera_plant(w, 30.0, default_camera(w), [13])
    >>> g.input_names, g.output_names[:4]
    (('flap', 'gust'), ('u_1', 'v_1', 'u_2', 'v_2'))
    """
    marker_outputs = [f"{e}_{c}_{k}" for k in marker_nodes for e in ("le", "te") for c in "xyz"]
    flap_out = [f"{f.name}_{q}" for f in wing.flaps for q in ("deflection", "rate", "hinge_moment")]
    sys = wing.state_space(
        V, rho, zeta=zeta, inputs="flaps+gust", outputs=[*marker_outputs, *keep, *flap_out]
    )
    _, P = wing.markers()
    base = np.array([P[2 * (k - 1) + e] for k in marker_nodes for e in (0, 1)])
    cam, z0 = camera_model(sys, camera, base, marker_outputs, keep=(*keep, *flap_out))
    nf = len(wing.flaps)

    def _one_gust(M: np.ndarray) -> np.ndarray:
        return np.hstack([M[:, :nf], M[:, nf:].sum(axis=1, keepdims=True)])

    B, D = _one_gust(cam.B), _one_gust(cam.D)
    rows = [sys.output_names.index(o) for o in marker_outputs]
    out = StateSpace(
        cam.A,
        B,
        cam.C,
        D,
        state_names=cam.state_names,
        input_names=[*cam.input_names[:nf], "gust"],
        output_names=cam.output_names,
    )
    out.meta.update(
        sys.meta,
        n_pixels=2 * len(base),
        V=float(V),
        z0=z0,
        marker_base=base,
        marker_C=sys.C[rows],
        marker_D=_one_gust(sys.D[rows]),
    )
    return out
