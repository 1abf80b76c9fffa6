"""TOML configuration: round trip, and one-line errors naming the key and the file."""

from __future__ import annotations

import dataclasses
import pickle
import tomllib
from pathlib import Path

import numpy as np
import pytest

import wingrom as wr
from wingrom.study import config


def test_default_round_trips_through_toml(tmp_path):
    text = config.to_toml(config.StudyConfig())
    data = tomllib.loads(text)
    assert set(data) == {
        "wing",
        "excitation",
        "reduction",
        "report",
        "estimation",
        "vision",
        "envelope",
        "run",
        "suppression",
    }
    p = tmp_path / "c.toml"
    p.write_text(text)
    assert config.load(p) == config.StudyConfig()


def test_partial_file_overrides_only_its_keys(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text('[wing]\nairspeed = 25\n[reduction]\norders = [1, 2, 3]\nmethods = ["bt"]\n')
    cfg = config.load(p)
    assert cfg.airspeed == 25.0 and cfg.orders == (1, 2, 3) and cfg.methods == ("bt",)
    assert cfg.rho == config.StudyConfig().rho


@pytest.mark.parametrize(
    "text, key",
    [
        ("[wing]\nairspeeed = 20\n", "airspeeed"),  # unknown key
        ("[wings]\nairspeed = 20\n", "wings"),  # unknown section
        ('[wing]\nairspeed = "fast"\n', "airspeed"),  # wrong type
        ("[wing]\nn_sections = 2.5\n", "n_sections"),
        ("[reduction]\nband_hz = [150, 0]\n", "band_hz"),  # inverted band
        ("[excitation]\nextra_rates_hz = [200.0]\n", "extra_rates_hz"),  # band above Nyquist
        ('[reduction]\nmethods = ["bt", "hankel"]\n', "methods"),
        ("[reduction]\norders = [0, 1]\n", "orders"),
        ('[wing]\nmodels = ["rayleigh"]\n', "models"),
        ("[wing\nairspeed = 20\n", "TOML"),  # syntax error
    ],
)
def test_bad_config_names_key_and_file(tmp_path, text, key):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(wr.ConfigError) as exc:
        config.load(p)
    msg = str(exc.value)
    assert key in msg and str(p) in msg and "\n" not in msg


def test_orders_beyond_n_are_an_error():
    cfg = config.StudyConfig(orders=(1, 181, 182))
    with pytest.raises(wr.ConfigError, match=r"orders.*182"):
        config.check_orders(cfg, 182, source="x.toml")
    assert config.check_orders(config.StudyConfig(orders="all"), 10) == tuple(range(1, 10))


DATA = Path(__file__).resolve().parents[1] / "data"


def test_a_file_with_the_flat_keys_of_every_section_still_loads():
    """study_config_flat.toml: every key of the eight study sections as the config wrote them
    before [suppression] joined the file; it reads back to the defaults."""
    text = (DATA / "study_config_flat.toml").read_text()
    assert "[suppression]" not in text and "[vision]" in text
    assert config.load(DATA / "study_config_flat.toml") == config.StudyConfig()


def test_every_section_is_printed_and_read_back(tmp_path, capsys):
    from wingrom import cli

    assert cli.main(["study", "--print-config"]) == 0
    text = capsys.readouterr().out
    data = tomllib.loads(text)
    assert list(data) == list(config.SECTIONS)
    for name, cls in config.SECTIONS.items():  # every key of every section, with its default
        assert set(data[name]) == {f.name for f in dataclasses.fields(cls)}
    assert data["suppression"]["order"] == config.SuppressionConfig().order
    p = tmp_path / "c.toml"
    p.write_text(text.replace("order = 12", "order = 10"))
    assert config.load(p).suppression.order == 10


def test_sections_and_bare_keys_name_the_same_settings():
    cfg = config.StudyConfig(n_sections=4, scheduler="none", wing="goland")
    assert cfg.wing == config.WingSection(wing="goland", n_sections=4)
    assert cfg.n_sections == cfg.wing.n_sections == 4 and cfg.run.scheduler == "none"
    # dataclasses.replace keeps the other sections and keys; pickling keeps the whole config
    r = dataclasses.replace(cfg, airspeed=25.0)
    assert r.wing.n_sections == 4 and r.wing.airspeed == 25.0 and r.run == cfg.run
    assert pickle.loads(pickle.dumps(cfg)) == cfg
    with pytest.raises(wr.ConfigError, match="speed: not a section or key"):
        config.StudyConfig(speed=3.0)
    with pytest.raises(AttributeError):
        _ = cfg.order  # a [suppression] key is read from its section only


def test_each_section_checks_itself_and_names_file_section_and_key():
    cases = [
        (config.WingSection(zeta=1.5), "[wing] zeta"),
        (config.ExcitationSection(duration=0.1), "[excitation] duration"),
        (config.ReductionSection(band_hz=(5.0, 1.0)), "[reduction] band_hz"),
        (config.ReportSection(acf_max_lag=0), "[report] acf_max_lag"),
        (config.EstimationSection(dropout=1.0), "[estimation] dropout"),
        (config.VisionSection(window_px=4), "[vision] window_px"),
        (config.EnvelopeSection(envelope_points=1), "[envelope] envelope_points"),
        (config.RunSection(scheduler="tcp://host"), "[run] scheduler"),
    ]
    for section, where in cases:
        with pytest.raises(wr.ConfigError) as exc:
            section.check("f.toml")
        assert str(exc.value).startswith(f"f.toml: {where}: ")
        assert exc.value.argument == f"f.toml: {where}" and exc.value.hint
    with pytest.raises(wr.ConfigError, match=r"\[suppression\] vision_measurement"):
        config.SuppressionConfig(vision_measurement="ekf")


def test_bands_in_rad_per_s_are_two_pi_hz():
    cfg = config.StudyConfig()
    assert cfg.band_rad() == (0.0, 2 * np.pi * 150.0)
    assert cfg.estimation.band_rad() == (0.0, 2 * np.pi * 250.0)
    assert cfg.suppression.band_rad() == (0.0, 2 * np.pi * 60.0)


def test_alleviation_frequency_weights_are_checked():
    # 0 is allowed where it switches a weight or its filter off, nowhere else
    ok = config.SuppressionConfig(alleviation_corner_hz=0.0, alleviation_highpass_weight=0.0)
    assert ok.alleviation_corner_hz == 0.0 and ok.alleviation_highpass_weight == 0.0
    for key, value in (
        ("alleviation_corner_hz", -0.3),
        ("alleviation_corner_order", 0),
        ("alleviation_highpass_weight", -1.0),
        ("alleviation_highpass_hz", 0.0),
        ("alleviation_highpass_order", 1.5),
    ):
        with pytest.raises(wr.ConfigError, match=rf"^config: \[suppression\] {key}: "):
            config.SuppressionConfig(**{key: value})
