"""Names the docstring Examples share, each run once per session: ``small_study()``, one
small study, and ``small_estimation()``, one small estimation run.

The report's Examples draw figures and tables from a study result; running a study in
each of them would cost a study per Example, so they share one (a 2-section wing, one
model, one method, one order, 1 s of response), run in this process: a local cluster
would cost more than the study (where a study runs is tested in tests/study). The
estimation report's Examples share ``(cfg, result)`` of one
:func:`~wingrom.experiments.estimation.run_estimation` the same way (a 2-section wing,
2 s records at 200 fps, three airspeeds).
"""

from __future__ import annotations

import functools
from typing import Any

import pytest


@pytest.fixture(scope="session", autouse=True)
def _shared_doctest_names(doctest_namespace: dict[str, Any], tmp_path_factory: Any) -> None:
    @functools.cache
    def small_study() -> Any:
        from wingrom.experiments.comparison import run_study
        from wingrom.study import StudyConfig

        cfg = StudyConfig(
            n_sections=2,
            models=("modal",),
            methods=("mflmr",),
            orders=(2,),
            paper_orders=(2,),
            duration=1.0,
            extra_rates_hz=(),
            scheduler="none",
        )
        return run_study(cfg, tmp_path_factory.mktemp("small_study"), progress=False)

    @functools.cache
    def small_estimation() -> tuple[Any, Any]:
        from wingrom.experiments.estimation import run_estimation
        from wingrom.study import StudyConfig

        cfg = StudyConfig(
            n_sections=2,
            camera_rate_hz=200.0,
            est_band_hz=(0.0, 100.0),
            est_duration=2.0,
            est_order=8,
            speeds=(30.0, 40.0, 50.0),
        )
        out = tmp_path_factory.mktemp("small_estimation")
        return cfg, run_estimation(cfg, out, progress=False)

    doctest_namespace["small_study"] = small_study
    doctest_namespace["small_estimation"] = small_estimation
