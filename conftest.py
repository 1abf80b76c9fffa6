"""Names the docstring Examples share: ``small_study()``, one small study run once per session.

The report's Examples draw figures and tables from a study result; running a study in
each of them would cost a study per Example, so they share one (a 2-section wing, one
model, one method, one order, 1 s of response).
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
            jobs=1,
        )
        return run_study(cfg, tmp_path_factory.mktemp("small_study"), progress=False)

    doctest_namespace["small_study"] = small_study
