"""Settings of every experiment: one frozen config of frozen sections, to and from TOML.

Each TOML table is a section dataclass here (:class:`WingSection`, :class:`ExcitationSection`,
:class:`ReductionSection`, :class:`ReportSection`, :class:`EstimationSection`,
:class:`VisionSection`, :class:`EnvelopeSection`, :class:`RunSection`,
:class:`SuppressionConfig`) with its keys, their defaults and one-line descriptions, and
its own ``check``; :class:`StudyConfig` holds one of each. So ``wingrom study
--print-config`` writes a complete file, and a typo in a key is reported with the key,
the section and the file instead of being ignored.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from ..aero import gust
from ..aero.flaps import Actuator, Flap
from ..aero.presets import PRESETS, build_wing, preset_name
from ..aero.wing import DAMPINGS, Wing
from ..errors import ConfigError, MethodError
from ..lti.bands import hz_to_rad
from ..reduction import registry
from ..reduction.registry import ELIMINATIONS, METHODS
from ..suppression.ekf import MEASUREMENTS

INPUTS = ("forces", "gust")
EXCITATIONS = ("gaussian", "dryden")
ALL_METHODS = tuple(METHODS)


def _key(default: Any, doc: str, *, may_be_empty: bool = False) -> Any:
    """A section key: its default and its one-line description (the TOML comment)."""
    return field(default=default, metadata={"doc": doc, "may_be_empty": may_be_empty})


def _where(key: str, section: str, source: str) -> str:
    return f"{source}: [{section}] {key}"


class _Section:
    """What every section has: its TOML table name and its own check."""

    SECTION: ClassVar[str] = ""

    def _bad(self, key: str, msg: str, source: str) -> ConfigError:
        where = _where(key, self.SECTION, source)
        return ConfigError(f"{where}: {msg}", argument=where, hint=msg)

    def _positive(self, keys: tuple[str, ...], source: str) -> None:
        for key in keys:
            if getattr(self, key) <= 0:
                raise self._bad(key, f"must be > 0, got {getattr(self, key)}", source)

    def check(self, source: str = "config") -> Any:
        """The section with its settings checked (names normalised where a section does so).

        Parameters
        ----------
        source : str
            Where the settings came from (a file name), named in error messages.

        Returns
        -------
        section
            The section itself, or a copy with normalised names.

        Raises
        ------
        ConfigError
            For the first invalid setting, naming ``source``, the section and the key.

        Examples
        --------
        >>> RunSection(jobs=-1).check("study.toml")
        Traceback (most recent call last):
        ...
        wingrom.errors.ConfigError: study.toml: [run] jobs: must be >= 0 ...
        """
        return self._check(source)

    def _check(self, source: str) -> Any:
        return self


@dataclass(frozen=True)
class WingSection(_Section):
    """``[wing]``: the model (preset, sections, airspeed, density, damping, inputs, outputs).

    Examples
    --------
    >>> WingSection().n_sections, WingSection().airspeed
    (13, 20.0)
    """

    SECTION: ClassVar[str] = "wing"
    wing: str = _key("paper", "wing: " + " | ".join(PRESETS) + " | a wing file (.toml)")
    n_sections: int = _key(13, "spanwise sections (the paper's wing)")
    lags: int = _key(
        0,
        "aerodynamic lag states per strip: 0 = Jones's two (the paper) | N = N lags "
        "fitted to Theodorsen's C(k) over k in [0, 2]",
    )
    airspeed: float = _key(20.0, "airspeed V, m/s")
    rho: float = _key(1.225, "air density, kg/m^3")
    zeta: float = _key(0.02, "structural damping ratio")
    models: tuple[str, ...] = _key(
        ("modal", "asjes"), "damping model per study model: Model 1 modal, Model 2 asjes"
    )
    inputs: str = _key("forces", "forces (paper: Gaussian forces) | gust")
    outputs: tuple[str, ...] = _key(("tip_heave",), "outputs (Wing.output_names())")

    def _check(self, source: str) -> WingSection:
        try:
            wing = preset_name(self.wing, arg=_where("wing", "wing", source))
        except ConfigError as exc:
            raise self._bad("wing", exc.hint or str(exc), source) from None
        out = self if wing == self.wing else dataclasses.replace(self, wing=wing)
        if out.n_sections < 2:
            raise self._bad("n_sections", "need at least 2 sections", source)
        if not 0 <= out.lags <= 12:
            raise self._bad("lags", f"must lie in 0..12 (0: Jones's lags), got {out.lags}", source)
        self._positive(("airspeed", "rho"), source)
        if not 0 <= out.zeta < 1:
            raise self._bad("zeta", f"must lie in [0, 1), got {out.zeta}", source)
        known = build_wing(wing, out.n_sections).output_names()
        unknown = [o for o in out.outputs if o not in known]
        if unknown:
            raise self._bad(
                "outputs",
                f"unknown output(s) {unknown}; e.g. tip_heave, tip_pitch, "
                f"heave_{out.n_sections}, pitch_1 (all: wingrom.aero.Wing.output_names())",
                source,
            )
        for m in out.models:
            if m not in DAMPINGS:
                raise self._bad("models", f"unknown damping model {m!r}; use {DAMPINGS}", source)
        if out.inputs not in INPUTS:
            raise self._bad("inputs", f"unknown {out.inputs!r}; use {INPUTS}", source)
        return out


@dataclass(frozen=True)
class ExcitationSection(_Section):
    """``[excitation]``: the gust or force record of the comparison study.

    Examples
    --------
    >>> ExcitationSection().duration, ExcitationSection().rate_hz
    (100.0, 100.0)
    """

    SECTION: ClassVar[str] = "excitation"
    excitation: str = _key("gaussian", "gaussian | dryden (inputs = gust)")
    duration: float = _key(100.0, "record length, s")
    rate_hz: float = _key(100.0, "the paper's sampling rate, Hz")
    extra_rates_hz: tuple[float, ...] = _key(
        (500.0,), "further rates that resolve the band (> 2 x band top)", may_be_empty=True
    )
    force_sigma: float = _key(1.0, "force std, N")
    moment_sigma: float = _key(0.1, "moment std, N m")
    gust_sigma: float = _key(1.0, "Dryden sigma_w, m/s")
    gust_length: float = _key(533.4, "Dryden scale length L_w, m")
    seed: int = _key(2021, "random seed")

    def _check(self, source: str) -> ExcitationSection:
        self._positive(("duration", "rate_hz", "force_sigma", "moment_sigma"), source)
        if self.excitation not in EXCITATIONS:
            raise self._bad("excitation", f"unknown {self.excitation!r}; use {EXCITATIONS}", source)
        if self.rate_hz * self.duration < 64:
            raise self._bad(
                "duration", "fewer than 64 samples at rate_hz; lengthen the record", source
            )
        return self


@dataclass(frozen=True)
class ReductionSection(_Section):
    """``[reduction]``: band, methods, eliminations and orders of the comparison study.

    Examples
    --------
    >>> [round(w, 3) for w in ReductionSection(band_hz=(0.0, 1.0)).band_rad()]
    [0.0, 6.283]
    """

    SECTION: ClassVar[str] = "reduction"
    band_hz: tuple[float, float] = _key((0.0, 150.0), "band (Table 1), Hz")
    methods: tuple[str, ...] = _key(ALL_METHODS, "methods: " + " ".join(ALL_METHODS))
    eliminations: tuple[str, ...] = _key(ELIMINATIONS, "truncate and/or spa (eq 20)")
    orders: tuple[int, ...] = _key(tuple(range(1, 61)), 'reduced orders, each 1..n-1 (or "all")')

    def band_rad(self) -> tuple[float, float]:
        """The reduction band in rad/s.

        Returns
        -------
        tuple of float
            ``2 pi band_hz``.

        Examples
        --------
        >>> ReductionSection().band_rad()[1] == hz_to_rad(150.0)
        True
        """
        return hz_to_rad(self.band_hz)  # type: ignore[return-value]

    def _check(self, source: str) -> ReductionSection:
        lo, hi = self.band_hz
        if not 0 <= lo < hi:
            raise self._bad("band_hz", f"need 0 <= low < high, got {list(self.band_hz)}", source)
        try:
            methods = tuple(registry.method(m, arg="methods") for m in self.methods)
        except MethodError as exc:
            raise self._bad("methods", exc.hint or str(exc), source) from None
        out = self if methods == tuple(self.methods) else dataclasses.replace(self, methods=methods)
        for e in out.eliminations:
            if e not in ELIMINATIONS:
                raise self._bad("eliminations", f"unknown {e!r}; use {ELIMINATIONS}", source)
        if out.orders != "all":
            for r in out.orders:
                if r < 1:
                    raise self._bad("orders", f"orders must be >= 1, got {r}", source)
        return out


@dataclass(frozen=True)
class ReportSection(_Section):
    """``[report]``: what the study's figures show.

    Examples
    --------
    >>> ReportSection().paper_orders
    (2, 4, 10, 20)
    """

    SECTION: ClassVar[str] = "report"
    paper_orders: tuple[int, ...] = _key(
        (2, 4, 10, 20), "orders shown in the figures (each among the orders run)"
    )
    acf_max_lag: int = _key(25, "lags of the Ljung-style acf column (acf_within_l)")

    def _check(self, source: str) -> ReportSection:
        if any(r < 1 for r in self.paper_orders):
            raise self._bad(
                "paper_orders", f"orders must be >= 1, got {list(self.paper_orders)}", source
            )
        if self.acf_max_lag < 1:
            raise self._bad("acf_max_lag", "must be >= 1", source)
        return self


@dataclass(frozen=True)
class EstimationSection(_Section):
    """``[estimation]``: the camera-and-filter experiment (``wingrom estimate``).

    Examples
    --------
    >>> EstimationSection().band_rad()[1] == hz_to_rad(250.0)
    True
    """

    SECTION: ClassVar[str] = "estimation"
    camera_rate_hz: float = _key(500.0, "camera frame rate, Hz")
    est_duration: float = _key(30.0, "record length, s")
    noise_px: float = _key(0.1, "pixel noise std, px")
    dropout: float = _key(0.5, "per-marker dropout probability of the dropout run")
    est_order: int = _key(14, "reduced filter order")
    est_band_hz: tuple[float, float] = _key(
        (0.0, 250.0), "reduction band of the filter model (camera Nyquist), Hz"
    )
    speeds: tuple[float, ...] = _key(
        (45.0, 50.0, 55.0, 60.0, 63.0, 66.0), "airspeeds of the flutter-approach runs, m/s"
    )
    forgetting: float = _key(1.0, "RLS forgetting factor (1 = none; memory 1/(1-f) samples)")

    def band_rad(self) -> tuple[float, float]:
        """The filter model's reduction band in rad/s.

        Returns
        -------
        tuple of float
            ``2 pi est_band_hz``.

        Examples
        --------
        >>> EstimationSection(est_band_hz=(0.0, 1.0)).band_rad()[1]
        6.283185307179586
        """
        return hz_to_rad(self.est_band_hz)  # type: ignore[return-value]

    def _check(self, source: str) -> EstimationSection:
        if self.camera_rate_hz <= 0 or self.est_duration <= 0:
            raise self._bad("camera_rate_hz", "camera_rate_hz and est_duration must be > 0", source)
        if self.noise_px <= 0:
            raise self._bad(
                "noise_px",
                f"must be > 0 (a filter needs measurement noise), got {self.noise_px}",
                source,
            )
        if not 0 <= self.dropout < 1:
            raise self._bad("dropout", f"must lie in [0, 1), got {self.dropout}", source)
        if self.est_order < 1:
            raise self._bad("est_order", "must be >= 1", source)
        elo, ehi = self.est_band_hz
        if not 0 <= elo < ehi:
            raise self._bad(
                "est_band_hz", f"need 0 <= low < high, got {list(self.est_band_hz)}", source
            )
        if ehi > self.camera_rate_hz / 2 + 1e-9:
            raise self._bad(
                "est_band_hz",
                f"{ehi} Hz is above the camera's Nyquist frequency {self.camera_rate_hz / 2} Hz",
                source,
            )
        if any(v <= 0 for v in self.speeds) or len(self.speeds) < 3:
            raise self._bad(
                "speeds", "need at least 3 airspeeds > 0 for the flutter-margin fit", source
            )
        if not 0 < self.forgetting <= 1:
            raise self._bad("forgetting", f"must lie in (0, 1], got {self.forgetting}", source)
        return self


@dataclass(frozen=True)
class VisionSection(_Section):
    """``[vision]``: rendered frames of the wing and their trackers (``wingrom track --render``).

    Examples
    --------
    >>> VisionSection().trackers[0], VisionSection().window_px
    ('centroid', 24)
    """

    SECTION: ClassVar[str] = "vision"
    vision_duration: float = _key(10.0, "rendered record length, s (camera_rate_hz)")
    marker_radius_mm: float = _key(6.0, "radius of the spherical markers, mm")
    background_grey: float = _key(40.0, "background grey level (8 bits)")
    marker_grey: float = _key(200.0, "marker peak grey level")
    noise_grey: float = _key(2.0, "sensor noise std, grey levels")
    psf_px: float = _key(0.5, "optical blur (Gaussian std), px")
    exposure: float = _key(0.0, "exposure / frame period (motion blur; 0 = none)")
    drift: float = _key(0.0, "illumination drift, relative amplitude")
    drift_period: float = _key(4.0, "drift period, s")
    occlusion_start: float = _key(5.0, "when the occluder appears, s")
    occlusion_duration: float = _key(0.2, "how long it hides the markers, s (0 = none)")
    occluded_fraction: float = _key(1 / 3, "fraction of the markers it hides (tip side)")
    trackers: tuple[str, ...] = _key(
        ("centroid", "kcf", "mosse", "csrt"),
        "trackers to compare (wingrom.vision.trackers.TRACKERS)",
    )
    reference_tracker: str = _key(
        "centroid", "tracker whose run feeds the filter, tracks.csv and the figures"
    )
    opencv_seconds: float = _key(0.4, "record length for kcf / csrt / mosse (they are slow), s")
    opencv_noise_px: float = _key(
        0.5, "filter's pixel noise std for kcf / csrt / mosse (integer boxes)"
    )
    window_px: int = _key(24, "search window, px")
    min_contrast: float = _key(20.0, "smallest marker contrast found, grey levels")
    gate_probability: float = _key(0.9999, "Mahalanobis gate (chi-square, 2 dof)")
    video_seconds: float = _key(0.6, "annotated video length around the occlusion, s")
    stereo: bool = _key(True, "add a second camera")

    def _check(self, source: str) -> VisionSection:
        self._positive(
            ("vision_duration", "marker_radius_mm", "drift_period", "opencv_seconds"), source
        )
        self._positive(("opencv_noise_px",), source)
        for key in ("background_grey", "marker_grey"):
            if not 0 <= getattr(self, key) <= 255:
                raise self._bad(key, f"a grey level in [0, 255], got {getattr(self, key)}", source)
        if self.marker_grey <= self.background_grey:
            raise self._bad("marker_grey", "must exceed background_grey (bright markers)", source)
        for key in (
            "noise_grey",
            "psf_px",
            "occlusion_duration",
            "occlusion_start",
            "video_seconds",
        ):
            if getattr(self, key) < 0:
                raise self._bad(key, f"must be >= 0, got {getattr(self, key)}", source)
        if not 0 <= self.exposure <= 1:
            raise self._bad(
                "exposure", f"a fraction of the frame period in [0, 1], got {self.exposure}", source
            )
        if not 0 <= self.drift < 1:
            raise self._bad("drift", f"must lie in [0, 1), got {self.drift}", source)
        if not 0 < self.occluded_fraction <= 1:
            raise self._bad(
                "occluded_fraction", f"must lie in (0, 1], got {self.occluded_fraction}", source
            )
        from ..vision.trackers import MIN_WINDOW_PX, TRACKERS  # OpenCV only when vision is checked

        for t in self.trackers:
            if t not in TRACKERS:
                raise self._bad(
                    "trackers", f"unknown tracker {t!r}; use {', '.join(TRACKERS)}", source
                )
        if self.reference_tracker not in TRACKERS:
            raise self._bad(
                "reference_tracker",
                f"unknown tracker {self.reference_tracker!r}; use {', '.join(TRACKERS)}",
                source,
            )
        if self.reference_tracker not in self.trackers:
            raise self._bad(
                "trackers",
                f"must include the reference_tracker {self.reference_tracker!r} (it feeds the "
                "filter and the figures)",
                source,
            )
        if self.window_px < MIN_WINDOW_PX:
            raise self._bad(
                "window_px", f"must be >= {MIN_WINDOW_PX} px, got {self.window_px}", source
            )
        if self.min_contrast <= 0:
            raise self._bad("min_contrast", f"must be > 0, got {self.min_contrast}", source)
        if not 0 < self.gate_probability < 1:
            raise self._bad(
                "gate_probability", f"must lie in (0, 1), got {self.gate_probability}", source
            )
        if self.occlusion_start + self.occlusion_duration > self.vision_duration:
            raise self._bad(
                "occlusion_start", "the occlusion must end within vision_duration", source
            )
        return self


@dataclass(frozen=True)
class EnvelopeSection(_Section):
    """``[envelope]``: the flight-envelope sweep (``wingrom envelope``).

    Examples
    --------
    >>> EnvelopeSection().envelope_rhos
    (1.225, 0.736)
    """

    SECTION: ClassVar[str] = "envelope"
    envelope_rhos: tuple[float, ...] = _key(
        (1.225, 0.736), "air densities, kg/m^3 (sea level, about 5000 m)"
    )
    envelope_points: int = _key(20, "airspeeds per density, V_f/5 .. max fraction")
    envelope_max_fraction: float = _key(0.95, "highest airspeed as a fraction of V_f")
    envelope_tolerance: float = _key(0.01, "in-band relative H-infinity error the order must reach")
    envelope_order: int = _key(10, "fixed order whose in-band error is shown")
    envelope_max_order: int = _key(40, "highest order searched for the tolerance")

    def _check(self, source: str) -> EnvelopeSection:
        if len(self.envelope_rhos) < 1 or any(r <= 0 for r in self.envelope_rhos):
            raise self._bad("envelope_rhos", "need at least one density > 0", source)
        if self.envelope_points < 2:
            raise self._bad(
                "envelope_points", f"need at least 2 airspeeds, got {self.envelope_points}", source
            )
        if not 0 < self.envelope_max_fraction < 1:
            raise self._bad(
                "envelope_max_fraction",
                f"must lie in (0, 1), got {self.envelope_max_fraction}",
                source,
            )
        if not 0 < self.envelope_tolerance < 1:
            raise self._bad(
                "envelope_tolerance", f"must lie in (0, 1), got {self.envelope_tolerance}", source
            )
        if self.envelope_order < 1 or self.envelope_max_order < 1:
            raise self._bad(
                "envelope_order", "envelope_order and envelope_max_order must be >= 1", source
            )
        if self.envelope_max_order < self.envelope_order:
            raise self._bad(
                "envelope_max_order",
                f"{self.envelope_max_order} is below envelope_order = {self.envelope_order}; "
                "the bisection searches 1..envelope_max_order, so give max >= envelope_order",
                source,
            )
        return self


@dataclass(frozen=True)
class RunSection(_Section):
    """``[run]``: where the study's tasks run.

    Examples
    --------
    >>> RunSection().scheduler
    'local'
    """

    SECTION: ClassVar[str] = "run"
    scheduler: str = _key(
        "local",
        "none (serial, in-process) | local (a Dask LocalCluster started by wingrom) | "
        "tcp://HOST:PORT (an existing Dask scheduler)",
    )
    jobs: int = _key(0, "worker processes of scheduler = local (0 = one per core)")

    def _check(self, source: str) -> RunSection:
        if self.jobs < 0:
            raise self._bad(
                "jobs", f"must be >= 0 (0 = one worker per core), got {self.jobs}", source
            )
        problem = scheduler_problem(self.scheduler)
        if problem:
            raise self._bad("scheduler", problem, source)
        return self


@dataclass(frozen=True)
class SuppressionConfig(_Section):
    """``[suppression]``: the camera-fed flutter-suppression loop (``wingrom suppress``).

    The vision-fed variant (``vision = true``) takes its renderer and tracker from the
    ``[vision]`` section of the same config.

    Examples
    --------
    >>> SuppressionConfig().order, SuppressionConfig().band_rad()[1] == hz_to_rad(60.0)
    (12, True)
    """

    SECTION: ClassVar[str] = "suppression"
    flap_sections: tuple[int, ...] = _key((7, 8, 9, 10, 11, 12, 13), "sections the flap spans")
    hinge: float = _key(0.7, "hinge chord fraction")
    actuator_hz: float = _key(25.0, "actuator bandwidth, Hz")
    actuator_damping: float = _key(0.7, "actuator damping ratio")
    max_deflection_deg: float = _key(15.0, "flap deflection limit, deg")
    max_rate_deg: float = _key(400.0, "flap rate limit, deg/s")
    frame_rate: float = _key(500.0, "camera frames per second")
    marker_nodes: tuple[int, ...] = _key((5, 9, 13), "nodes carrying edge markers")
    design_factor: float = _key(
        1.05, "flutter-suppression design airspeed / open-loop flutter speed"
    )
    order: int = _key(12, "controller (reduced model) order")
    band_hz: float = _key(60.0, "MFLMR band (0, band_hz), Hz")
    effort_weight: float = _key(2e6, "LQR flap weight of the flutter-suppression design")
    recovery: float = _key(0.3, "loop-transfer recovery at the flap input")
    noise_px: float = _key(0.1, "pixel noise std (design and simulation), px")
    alleviation_factor: float = _key(
        0.8, "gust-alleviation design airspeed / flutter speed (scheduled below flutter)"
    )
    alleviation_effort_weight: float = _key(1e4, "gust-alleviation LQR weight on the flap")
    alleviation_weight: float = _key(1.3, "gust-alleviation LQR weight on the root bending")
    alleviation_recovery: float = _key(0.03, "gust-alleviation loop-transfer recovery")
    alleviation_corner_hz: float = _key(
        0.2,
        "gust-alleviation: corner of the low-pass through which the root bending is "
        "weighted, Hz (0: the root bending itself)",
    )
    alleviation_corner_order: int = _key(
        1, "gust-alleviation: first-order sections of that low-pass"
    )
    alleviation_highpass_weight: float = _key(
        1e5,
        "gust-alleviation LQR weight on the high-passed flap command, on top of "
        "alleviation_effort_weight (0: none)",
    )
    alleviation_highpass_hz: float = _key(1.5, "gust-alleviation: corner of that high-pass, Hz")
    alleviation_highpass_order: int = _key(
        1, "gust-alleviation: first-order sections of that high-pass"
    )
    switch_factor: float = _key(
        0.9,
        "airspeed / open-loop flutter speed at which the schedule switches from gust "
        "alleviation to flutter suppression",
    )
    analysed_factors: tuple[float, ...] = _key(
        (0.5, 0.8, 0.9, 0.95, 0.975, 1.0, 1.1, 1.2, 1.25),
        "airspeeds / flutter speed of the saved plant_<V>.npz and scheduled controller_<V>.npz",
    )
    export: str = _key(
        "",
        "folder for the C99 and .mat controllers (wingrom suppress --export; empty: none)",
        may_be_empty=True,
    )
    gust_sigma: float = _key(1.0, "Dryden intensity, m/s")
    gust_length: float = _key(50.0, "Dryden scale length, m")
    duration: float = _key(10.0, "Dryden simulation length, s")
    zeta: float = _key(0.02, "modal structural damping")
    order_study: tuple[int, ...] = _key(
        (6, 8, 10, 12, 16, 20, 30),
        "reduced orders compared with the full-order LQG (empty: skip)",
        may_be_empty=True,
    )
    schedule_order: int = _key(
        20, "order of the interpolated flutter schedule's common basis (0: skip it)"
    )
    schedule_reference: float = _key(
        0.95, "airspeed of its basis plant / open-loop flutter speed (below 1: stable)"
    )
    schedule_factors: tuple[float, ...] = _key(
        (0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5),
        "its design airspeeds / flutter speed (covering the sweep 0.5-1.5)",
    )
    schedule_recovery: tuple[float, ...] = _key(
        (0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 3.0, 0.3, 0.3, 0.3),
        "loop-transfer recovery per schedule_factors speed (empty: recovery everywhere)",
        may_be_empty=True,
    )
    schedule_effort_weight: tuple[float, ...] = _key(
        (2e6, 2e6, 2e6, 2e6, 2e6, 5e6, 2.4e6, 1.4e7, 2e6, 2e6, 2e6),
        "LQR flap weight per schedule_factors speed (empty: effort_weight everywhere)",
        may_be_empty=True,
    )
    schedule_noise_px: tuple[float, ...] = _key(
        (0.1, 0.1, 0.1, 0.1, 0.1, 0.35, 0.3, 0.33, 0.1, 0.1, 0.1),
        "pixel-noise std of the Kalman predictor's design per schedule_factors speed, px "
        "(a slower predictor above noise_px; empty: noise_px everywhere)",
        may_be_empty=True,
    )
    schedule_lead_gain: tuple[float, ...] = _key(
        (1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.54, 1.0, 1.0, 1.0),
        "gain of the lead F = g (z - zero) / (z - pole) on the command, per schedule_factors "
        "speed (empty: no lead)",
        may_be_empty=True,
    )
    schedule_lead_zero: tuple[float, ...] = _key(
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.15, 0.0, 0.0, 0.0),
        "zero of that lead per schedule_factors speed, in (-1, 1) (zero = pole: none)",
        may_be_empty=True,
    )
    schedule_lead_pole: tuple[float, ...] = _key(
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.27, 0.0, 0.0, 0.0),
        "pole of that lead per schedule_factors speed, in (-1, 1)",
        may_be_empty=True,
    )
    gust_scale: float = _key(
        0.05, "CS-25 1-cos gusts: model / full-scale length (0.25 m chord / 5 m MAC)"
    )
    gust_reference_speed: float = _key(
        130.0,
        "CS-25 1-cos gusts: the full-scale design cruise speed V_C (m/s EAS) that the "
        "model's V_C stands for; gust velocities scale by model V_C / this",
    )
    gust_cruise_factor: float = _key(
        0.96,
        "CS-25 1-cos gusts: the model's design cruise speed V_C / flutter speed "
        "(0.8 gust_dive_factor, CS-25.335(b)); U_ref is full up to V_C",
    )
    gust_dive_factor: float = _key(
        1.2,
        "CS-25 1-cos gusts: the model's design dive speed V_D / flutter speed (the top of "
        "the envelope); U_ref is halved there (CS-25.341(a)(5)(ii))",
    )
    gust_factors: tuple[float, ...] = _key(
        (0.8, 1.0, 1.1, 1.2),
        "airspeeds / flutter speed of the CS-25 1-cos gust cases, up to gust_dive_factor",
    )
    vision: bool = _key(False, "also run the loop fed by pixels tracked in rendered frames")
    vision_gate_px: float = _key(
        2.0, "linear-camera-model error added to the tracking gate's covariance, px"
    )
    vision_gust_sigma: float = _key(
        1.0, "Dryden intensity of the vision-fed runs, m/s (docs/suppression.md)"
    )
    vision_measurement: str = _key(
        "perspective",
        "measurement model of the camera-fed controller: perspective (extended Kalman "
        "predictor on the exact projection) | linear (the camera linearised at rest)",
    )

    def __post_init__(self) -> None:
        self._check("config")

    def _check(self, source: str) -> SuppressionConfig:
        zero_ok = (
            "zeta",
            "recovery",
            "alleviation_recovery",
            "alleviation_corner_hz",
            "alleviation_highpass_weight",
        )

        def number(key: str, v: Any, low: float, closed: bool) -> None:
            ok = isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
            if not ok or not (v >= low if closed else v > low):
                raise self._bad(
                    key, f"must be a number {'>=' if closed else '>'} {low:g}, got {v!r}", source
                )

        for f in dataclasses.fields(self):
            key, v, kind = f.name, getattr(self, f.name), str(f.type)
            if kind == "float":
                number(key, v, 0.0, key in zero_ok)
            elif kind == "int":
                low = 0 if key == "schedule_order" else 1
                if isinstance(v, bool) or not isinstance(v, int) or v < low:
                    raise self._bad(key, f"must be an integer >= {low}, got {v!r}", source)
            elif kind == "tuple[int, ...]":
                if not isinstance(v, tuple | list) or not all(
                    isinstance(x, int) and not isinstance(x, bool) and x >= 1 for x in v
                ):
                    raise self._bad(key, f"must be a list of integers >= 1, got {v!r}", source)
            elif kind == "tuple[float, ...]":
                if not isinstance(v, tuple | list):
                    raise self._bad(key, f"must be a list of numbers, got {v!r}", source)
                for x in v:
                    if key in ("schedule_lead_zero", "schedule_lead_pole"):
                        number(key, x, -1.0, False)
                        if not x < 1.0:
                            raise self._bad(key, f"must lie in (-1, 1), got {x!r}", source)
                    else:
                        number(key, x, 0.0, False)
        if not 0.0 < self.hinge < 1.0:
            raise self._bad(
                "hinge", f"a chord fraction strictly between 0 and 1, got {self.hinge!r}", source
            )
        if not self.flap_sections or len(set(self.flap_sections)) != len(self.flap_sections):
            raise self._bad(
                "flap_sections",
                f"a non-empty list of distinct section numbers, got {self.flap_sections!r}",
                source,
            )
        if not self.alleviation_factor < self.switch_factor < 1:
            raise self._bad(
                "switch_factor",
                f"must lie between alleviation_factor ({self.alleviation_factor:g}) and 1 "
                f"(a margin below flutter), got {self.switch_factor!r}",
                source,
            )
        factors = self.analysed_factors
        if len(set(factors)) < 2 or min(factors) <= 0:
            raise self._bad(
                "analysed_factors",
                f"a schedule needs at least two distinct airspeeds > 0, got {list(factors)}",
                source,
            )
        lead_keys = ("schedule_lead_gain", "schedule_lead_zero", "schedule_lead_pole")
        if len({bool(getattr(self, key)) for key in lead_keys}) != 1:
            raise self._bad(
                "schedule_lead_gain",
                "schedule_lead_gain, schedule_lead_zero and schedule_lead_pole are given "
                "together or all left empty",
                source,
            )
        per_speed = ("schedule_recovery", "schedule_effort_weight", "schedule_noise_px")
        for key in (*per_speed, *lead_keys):
            per = getattr(self, key)
            if per and len(per) != len(self.schedule_factors):
                raise self._bad(
                    key,
                    f"one value per schedule_factors speed ({len(self.schedule_factors)}), "
                    f"got {len(per)}; or [] for the single setting",
                    source,
                )
        self._positive(("gust_scale", "gust_reference_speed"), source)
        if not self.gust_cruise_factor < self.gust_dive_factor:
            raise self._bad(
                "gust_cruise_factor",
                f"the design cruise speed must lie below the dive speed (gust_dive_factor "
                f"{self.gust_dive_factor:g}), got {self.gust_cruise_factor!r}",
                source,
            )
        if not self.gust_factors or max(self.gust_factors) > self.gust_dive_factor:
            raise self._bad(
                "gust_factors",
                f"one or more airspeeds up to gust_dive_factor ({self.gust_dive_factor:g}; "
                f"CS-25.341 defines no gust above V_D), got {list(self.gust_factors)}",
                source,
            )
        if not isinstance(self.vision, bool):
            raise self._bad("vision", f"true or false, got {self.vision!r}", source)
        if self.vision_measurement not in MEASUREMENTS:
            raise self._bad(
                "vision_measurement",
                f"one of {', '.join(MEASUREMENTS)}, got {self.vision_measurement!r}",
                source,
            )
        for key in ("vision_gate_px", "vision_gust_sigma"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, int | float) or not v > 0:
                raise self._bad(key, f"must be a number > 0, got {v!r}", source)
        return self

    def band_rad(self) -> tuple[float, float]:
        """The controller models' reduction band ``(0, band_hz)`` in rad/s.

        Returns
        -------
        tuple of float
            ``(0, 2 pi band_hz)``.

        Examples
        --------
        >>> SuppressionConfig(band_hz=1.0).band_rad()
        (0.0, 6.283185307179586)
        """
        return hz_to_rad((0.0, self.band_hz))  # type: ignore[return-value]

    def cs25_gust(self, H_full: float, V: float, V_f: float) -> tuple[float, float]:
        """The model-scale CS-25.341(a) 1-cos gust of full-scale gradient ``H_full``.

        Lengths scale by ``gust_scale``, velocities by one fixed ratio, the model's design
        cruise speed ``V_C = gust_cruise_factor V_f`` over the full-scale
        ``gust_reference_speed``, so the model at airspeed ``V`` stands for the aircraft
        at ``V gust_reference_speed / V_C`` and meets its gust angle. ``U_ref`` is full up
        to ``V_C`` and halved at ``V_D = gust_dive_factor V_f``
        (:func:`wingrom.aero.gust.design_speed_factor`); sea level, ``F_g = 1``.

        Parameters
        ----------
        H_full : float
            Full-scale gust gradient (m), 9.144-106.68 m.
        V : float
            Model airspeed (m/s), at most ``V_D``.
        V_f : float
            The model's open-loop flutter speed (m/s).

        Returns
        -------
        H : float
            Model-scale gradient (m).
        U_ds : float
            Model-scale design gust velocity (m/s).

        Raises
        ------
        WingromError
            For ``H_full`` outside CS-25.341's range or ``V`` above ``V_D``.

        References
        ----------
        EASA CS-25 Amendment 27, CS 25.341(a), CS 25.335(b).

        Examples
        --------
        At the design dive speed the gust is half the cruise-speed one:

        >>> cfg = SuppressionConfig()
        >>> H, U_c = cfg.cs25_gust(106.68, 0.96 * 70.0, 70.0)
        >>> _, U_d = cfg.cs25_gust(106.68, 1.2 * 70.0, 70.0)
        >>> round(H, 3), round(U_c, 3), round(U_d / U_c, 12)
        (5.334, 8.824, 0.5)
        """
        V_C = self.gust_cruise_factor * V_f
        factor = gust.design_speed_factor(V, V_C, self.gust_dive_factor * V_f)
        scale = V_C / self.gust_reference_speed
        return self.gust_scale * H_full, gust.design_gust_velocity(H_full) * factor * scale

    def flapped_wing(self, wing: str = "paper") -> Wing:
        """The configured wing (:func:`~wingrom.aero.presets.build_wing`) with this flap.

        Parameters
        ----------
        wing : str
            A preset name or a wing file (the config's ``[wing] wing``).

        Returns
        -------
        Wing
            The wing.

        Examples
        --------
        >>> len(SuppressionConfig().flapped_wing().flaps)
        1
        """
        act = Actuator(
            self.actuator_hz,
            self.actuator_damping,
            float(np.deg2rad(self.max_deflection_deg)),
            float(np.deg2rad(self.max_rate_deg)),
        )
        return build_wing(wing).with_flaps(Flap(self.flap_sections, self.hinge, act))


#: The sections of :class:`StudyConfig`, in TOML order.
SECTIONS: dict[str, type] = {
    s.SECTION: s
    for s in (
        WingSection,
        ExcitationSection,
        ReductionSection,
        ReportSection,
        EstimationSection,
        VisionSection,
        EnvelopeSection,
        RunSection,
        SuppressionConfig,
    )
}
#: Keys that may be given to :class:`StudyConfig` bare (``StudyConfig(airspeed=25.0)``) and
#: read from it bare (``cfg.airspeed``): every key of the sections but ``[suppression]``
#: (whose keys repeat some of the others' names: read ``cfg.suppression.zeta``).
_BARE: dict[str, str] = {
    f.name: name
    for name, cls in SECTIONS.items()
    if name != "suppression"
    for f in dataclasses.fields(cls)
}


@dataclass(frozen=True, init=False)
class StudyConfig:
    """Every setting of every experiment: one frozen section per TOML table.

    The paper's comparison study (Section IV) is the default. ``cfg.wing``,
    ``cfg.excitation``, ... are the sections; a key of any section but ``[suppression]``
    may also be given and read bare: ``StudyConfig(n_sections=2).n_sections`` is
    ``cfg.wing.n_sections``. Construct directly for Python use and check with
    :func:`validate` (each section's ``check`` and the checks across sections), or read a
    file with :func:`load`; :func:`to_toml` writes every section (``wingrom study
    --print-config``). ``dataclasses.replace(cfg, airspeed=25.0)`` changes one key and keeps
    the rest; the two keys named like their section are changed through the section:
    ``dataclasses.replace(cfg, wing=dataclasses.replace(cfg.wing, wing="goland"))``.

    Parameters
    ----------
    **settings
        Sections by name (``wing=WingSection(...)``) and bare keys (``airspeed=25.0``;
        ``wing="goland"`` is the ``[wing] wing`` key), applied after the sections.

    Raises
    ------
    ConfigError
        For a keyword that is neither a section nor a key of one.

    References
    ----------
    The paper's Section IV.A and Table 1 (wing, excitation, sample rate, band).

    Examples
    --------
    >>> cfg = StudyConfig()
    >>> cfg.wing.wing, cfg.reduction.band_hz, cfg.rate_hz, len(cfg.orders)
    ('paper', (0.0, 150.0), 100.0, 60)
    >>> StudyConfig(n_sections=2).wing.n_sections
    2
    """

    wing: WingSection
    excitation: ExcitationSection
    reduction: ReductionSection
    report: ReportSection
    estimation: EstimationSection
    vision: VisionSection
    envelope: EnvelopeSection
    run: RunSection
    suppression: SuppressionConfig

    def __init__(self, **settings: Any) -> None:
        sections: dict[str, Any] = {}
        bare: dict[str, dict[str, Any]] = {}
        for key, value in settings.items():
            cls = SECTIONS.get(key)
            if cls is not None and isinstance(value, cls):
                sections[key] = value
            elif key in _BARE:
                bare.setdefault(_BARE[key], {})[key] = value
            else:
                raise ConfigError(
                    f"{key}: not a section or key of StudyConfig; sections: {', '.join(SECTIONS)}",
                    argument=key,
                )
        for name, cls in SECTIONS.items():
            sec = sections.get(name) or cls()
            if name in bare:
                sec = dataclasses.replace(sec, **bare[name])
            object.__setattr__(self, name, sec)

    def __getattr__(self, name: str) -> Any:
        section = _BARE.get(name)
        if section is None or name.startswith("__"):
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        try:
            return getattr(self.__dict__[section], name)
        except KeyError:  # not constructed yet (unpickling)
            raise AttributeError(name) from None

    def band_rad(self) -> tuple[float, float]:
        """The comparison study's reduction band in rad/s (``[reduction] band_hz``).

        Returns
        -------
        tuple of float
            ``2 pi band_hz``.

        Examples
        --------
        >>> [round(w, 3) for w in StudyConfig(band_hz=(0.0, 1.0)).band_rad()]
        [0.0, 6.283]
        """
        return self.reduction.band_rad()


QUICK = {
    "duration": 30.0,
    "methods": ("bt", "mflmr", "modal", "irka"),
    "orders": (1, 2, 4, 6, 10, 20),
}
#: ``wingrom track --render --quick``: a 1.5 s record, a 0.1 s occlusion, KCF and MOSSE on
#: 0.2 s through it.
VISION_QUICK = {
    "vision_duration": 1.5,
    "occlusion_start": 0.6,
    "occlusion_duration": 0.1,
    "opencv_seconds": 0.2,
    "video_seconds": 0.4,
    "trackers": ("centroid", "kcf", "mosse"),
}


def _check_value(cls: type, name: str, value: Any, where: str) -> Any:
    f = {f.name: f for f in dataclasses.fields(cls)}[name]
    default = f.default
    if name == "orders" and value == "all":
        return "all"
    if isinstance(default, tuple):
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{where}: expected a list, got {value!r}", argument=where)
        item = type(default[0]) if default else str
        out = tuple(_scalar(v, item, where) for v in value)
        if name == "band_hz" and len(out) != 2:
            raise ConfigError(f"{where}: expected [low, high] in Hz, got {value!r}", argument=where)
        if not out and not f.metadata["may_be_empty"]:
            raise ConfigError(f"{where}: must not be empty", argument=where)
        return out
    return _scalar(value, type(default), where)


def _scalar(value: Any, kind: type, where: str) -> Any:
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
        raise ConfigError(f"{where}: expected {kind.__name__}, got {value!r}", argument=where)
    if kind is float and not math.isfinite(value):
        raise ConfigError(f"{where}: must be finite, got {value!r}", argument=where)
    return value


def validate(cfg: StudyConfig, source: str = "config") -> StudyConfig:
    """Check every section (its own ``check``) and the settings that span sections.

    Parameters
    ----------
    cfg : StudyConfig
        The settings.
    source : str
        Where they came from (a file name), named in error messages.

    Returns
    -------
    StudyConfig
        ``cfg``, with a method name in its canonical case (``"MFLMR"`` -> ``"mflmr"``).

    Raises
    ------
    ConfigError
        For the first invalid setting, naming ``source``, the section and the key.

    Examples
    --------
    >>> validate(StudyConfig(zeta=0.05)).zeta
    0.05
    >>> validate(StudyConfig(zeta=2.0), "study.toml")
    Traceback (most recent call last):
    ...
    wingrom.errors.ConfigError: study.toml: [wing] zeta: must lie in [0, 1), got 2.0
    """
    checked = {name: getattr(cfg, name).check(source) for name in SECTIONS}
    if any(checked[n] is not getattr(cfg, n) for n in SECTIONS):
        cfg = StudyConfig(**checked)
    w, x, r, e, v = cfg.wing, cfg.excitation, cfg.reduction, cfg.estimation, cfg.vision
    if x.excitation == "dryden" and w.inputs != "gust":
        raise x._bad(
            "excitation", 'dryden turbulence drives inputs = "gust"; set [wing] inputs', source
        )
    hi = r.band_hz[1]
    for rate in x.extra_rates_hz:
        if rate <= 2 * hi:
            raise x._bad(
                "extra_rates_hz",
                f"{rate} Hz cannot resolve the band up to {hi} Hz (Nyquist {rate / 2} Hz); "
                f"use a rate above {2 * hi} Hz",
                source,
            )
    if r.orders != "all":
        missing = [k for k in cfg.report.paper_orders if k not in r.orders]
        # the default figure orders show those the study runs; orders the user names must run
        if missing and cfg.report.paper_orders != ReportSection().paper_orders:
            raise cfg.report._bad(
                "paper_orders",
                f"{missing} are not among [reduction] orders; the figures show orders that "
                "the study computes",
                source,
            )
    if v.occlusion_duration > 0 and v.occlusion_start * e.camera_rate_hz < 1:
        raise v._bad("occlusion_start", "must be > 0: the markers are detected in frame 0", source)
    return cfg


def quick_vision(cfg: StudyConfig) -> StudyConfig:
    """The ``wingrom track --render --quick`` variant (see :data:`VISION_QUICK`).

    Parameters
    ----------
    cfg : StudyConfig
        The configuration.

    Returns
    -------
    StudyConfig
        ``cfg`` with a short record.

    Examples
    --------
    >>> quick_vision(StudyConfig()).vision.vision_duration
    1.5
    """
    return dataclasses.replace(cfg, **VISION_QUICK)


SCHEDULERS = ("none", "local")


def scheduler_problem(value: str) -> str:
    """What is wrong with a ``scheduler`` setting, or ``""`` when it is usable.

    Parameters
    ----------
    value : str
        ``"none"``, ``"local"`` or a Dask scheduler address ``tcp://HOST:PORT``.

    Returns
    -------
    str
        An explanation that ends with the fix, or the empty string.

    Examples
    --------
    >>> scheduler_problem("tcp://127.0.0.1:8786")
    ''
    >>> scheduler_problem("tcp://127.0.0.1")
    "'tcp://127.0.0.1' has no port; use none, local or tcp://HOST:PORT"
    """
    fix = "use none, local or tcp://HOST:PORT"
    if value in SCHEDULERS:
        return ""
    if not value.startswith(("tcp://", "tls://")):
        return f"unknown scheduler {value!r}; {fix}"
    host, sep, port = value.split("://", 1)[1].rpartition(":")
    if not sep or not port:
        return f"{value!r} has no port; {fix}"
    if not host:
        return f"{value!r} has no host; {fix}"
    if not port.isdigit() or not 0 < int(port) < 65536:
        return f"{value!r}: port {port!r} is not a number in 1..65535; {fix}"
    return ""


def check_orders(cfg: StudyConfig, n: int, source: str = "config") -> tuple[int, ...]:
    """The order list for an ``n``-state model; orders beyond ``n - 1`` are an error.

    Parameters
    ----------
    cfg : StudyConfig
        The settings (``orders`` may be ``"all"``).
    n : int
        Number of states of the full model.
    source : str
        Where the settings came from, named in error messages.

    Returns
    -------
    tuple of int
        The reduced orders, ``1 .. n - 1`` for ``"all"``.

    Raises
    ------
    ConfigError
        When an order reaches ``n``.

    Examples
    --------
    >>> check_orders(StudyConfig(orders=(1, 2, 4)), 28)
    (1, 2, 4)
    >>> check_orders(StudyConfig(orders="all"), 4)
    (1, 2, 3)
    """
    paper_orders = cfg.report.paper_orders
    big = [r for r in paper_orders if r >= n]
    if big and paper_orders != ReportSection().paper_orders:
        raise cfg.report._bad(
            "paper_orders", f"{big} reach the full order {n}; orders must be 1..{n - 1}", source
        )
    orders = cfg.reduction.orders
    if orders == "all":
        return tuple(range(1, n))
    too_big = [r for r in orders if r >= n]
    if too_big:
        raise cfg.reduction._bad(
            "orders", f"{too_big} reach the full order {n}; orders must be 1..{n - 1}", source
        )
    return tuple(orders)


def check_estimation(cfg: StudyConfig, n: int, source: str = "config") -> int:
    """The filter order ``est_order`` checked against the ``n`` states of the wing.

    Parameters
    ----------
    cfg : StudyConfig
        The settings.
    n : int
        States of the full camera model (those of the study wing).
    source : str
        The config file, named in the message.

    Returns
    -------
    int
        The order.

    Raises
    ------
    ConfigError
        If ``est_order`` is not below ``n``.

    Examples
    --------
    >>> check_estimation(StudyConfig(est_order=500), 182, "my.toml")
    Traceback (most recent call last):
    ...
    wingrom.errors.ConfigError: my.toml: [estimation] est_order: must be 1..181 ...
    """
    order = cfg.estimation.est_order
    if not 1 <= order < n:
        raise cfg.estimation._bad(
            "est_order",
            f"must be 1..{n - 1} for the {n}-state {cfg.wing.wing} wing, got {order}",
            source,
        )
    return order


def from_dict(data: dict[str, Any], source: str = "config") -> StudyConfig:
    """Build a config from ``{section: {key: value}}``; unknown keys are errors.

    Parameters
    ----------
    data : dict
        Parsed TOML: a table per section.
    source : str
        Where the data came from, named in error messages.

    Returns
    -------
    StudyConfig
        The validated settings; keys not given keep their defaults.

    Raises
    ------
    ConfigError
        For an unknown section or key, a value of the wrong type or an invalid setting.

    Examples
    --------
    >>> from_dict({"wing": {"airspeed": 25}}).wing.airspeed
    25.0
    >>> from_dict({"suppression": {"order": 10}}).suppression.order
    10
    >>> from_dict({"wing": {"speed": 25}})
    Traceback (most recent call last):
    ...
    wingrom.errors.ConfigError: config: [wing] speed: unknown key; keys of [wing]: ...
    """
    sections: dict[str, Any] = {}
    for section, table in data.items():
        cls = SECTIONS.get(section)
        if cls is None:
            raise ConfigError(
                f"{source}: [{section}]: unknown section; use {sorted(SECTIONS)}",
                argument=f"{source}: [{section}]",
            )
        if not isinstance(table, dict):
            raise ConfigError(
                f"{source}: {section}: expected a [{section}] table",
                argument=f"{source}: {section}",
            )
        keys = {f.name for f in dataclasses.fields(cls)}
        values = {}
        for key, value in table.items():
            where = _where(key, section, source)
            if key not in keys:
                raise ConfigError(
                    f"{where}: unknown key; keys of [{section}]: " + ", ".join(sorted(keys)),
                    argument=where,
                )
            values[key] = _check_value(cls, key, value, where)
        try:
            sections[section] = cls(**values)
        except ConfigError:
            # a section that checks itself on construction: report it with the file
            sections[section] = _unchecked(cls, values).check(source)
    return validate(StudyConfig(**sections), source)


def _unchecked(cls: type, values: dict[str, Any]) -> Any:
    """A self-checking section built without its check (to check it naming the file)."""
    obj = object.__new__(cls)
    for f in dataclasses.fields(cls):
        object.__setattr__(obj, f.name, values.get(f.name, f.default))
    return obj


def load(path: str | Path) -> StudyConfig:
    """Read a TOML file; syntax errors, unknown keys and bad values raise ConfigError.

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file.

    Returns
    -------
    StudyConfig
        The validated settings.

    Raises
    ------
    ConfigError
        For an unreadable file, invalid TOML or an invalid setting (naming the file).

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     f = os.path.join(d, "study.toml")
    ...     _ = open(f, "w").write("[reduction]\\norders = [2, 4]\\n")
    ...     load(f).reduction.orders
    (2, 4)
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(
            f"{path}: cannot read the config file ({exc.strerror})", argument=str(path)
        ) from exc
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{path}: is not a UTF-8 text file (byte {exc.start}); a config is TOML text "
            "(see wingrom study --print-config)",
            argument=str(path),
        ) from exc
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML ({exc})", argument=str(path)) from exc
    return from_dict(data, str(path))


def _toml_value(v: Any) -> str:
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, tuple | list):
        if (
            len(v) > 8
            and all(isinstance(x, int) for x in v)
            and list(v) == list(range(v[0], v[-1] + 1))
        ):
            return "[" + ", ".join(str(x) for x in v) + "]"
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(v)


def to_toml(cfg: StudyConfig) -> str:
    """The config as a commented TOML document (what ``--print-config`` writes).

    Parameters
    ----------
    cfg : StudyConfig
        The settings.

    Returns
    -------
    str
        Every key of every section with its value and description; :func:`load` reads
        it back.

    Examples
    --------
    >>> text = to_toml(StudyConfig())
    >>> "[wing]" in text and "[suppression]" in text
    True
    >>> from_dict(__import__("tomllib").loads(text)) == StudyConfig()
    True
    """
    lines = ["# wingrom configuration; every key is optional (defaults shown)."]
    for name in SECTIONS:
        section = getattr(cfg, name)
        lines += ["", f"[{name}]"]
        for f in dataclasses.fields(section):
            value = _toml_value(getattr(section, f.name))
            lines.append(f"{f.name} = {value}  # {f.metadata['doc']}")
    return "\n".join(lines) + "\n"


def quick(cfg: StudyConfig) -> StudyConfig:
    """The ``--quick`` variant: fewer methods and orders, a 30 s record.

    Parameters
    ----------
    cfg : StudyConfig
        The settings to shorten.

    Returns
    -------
    StudyConfig
        ``cfg`` with the methods, orders and duration of ``QUICK``.

    Examples
    --------
    >>> q = quick(StudyConfig())
    >>> q.reduction.methods, q.reduction.orders
    (('bt', 'mflmr', 'modal', 'irka'), (1, 2, 4, 6, 10, 20))
    """
    return dataclasses.replace(cfg, **QUICK)
