"""The command line's parser: help on every flag, --quiet on every command, --print-config."""

import argparse
import dataclasses
import tomllib

import pytest

from wingrom.cli import main, parser
from wingrom.study import config as cfgmod


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    (sub,) = (a for a in parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_every_subcommand_is_walked():
    names = set(_subcommands())
    assert {"study", "reduce", "suppress", "calibrate", "info"} <= names and len(names) >= 11


@pytest.mark.parametrize("name", sorted(_subcommands()))
def test_every_flag_and_argument_has_help(name):
    p = _subcommands()[name]
    bare = [
        "/".join(a.option_strings) or a.dest
        for a in p._actions
        if a.help in (None, "") and a.help is not argparse.SUPPRESS
    ]
    assert not bare, f"wingrom {name}: no help text for {', '.join(bare)}"


def test_top_level_flags_have_help():
    bare = [a.dest for a in parser()._actions if not a.help]
    assert bare == []


@pytest.mark.parametrize("name", sorted(_subcommands()))
def test_every_subcommand_takes_quiet(name):
    flags = {f for a in _subcommands()[name]._actions for f in a.option_strings}
    assert "--quiet" in flags


def test_print_config_prints_every_section_and_key(capsys):
    assert main(["study", "--print-config"]) == 0
    printed = tomllib.loads(capsys.readouterr().out)
    cfg = cfgmod.StudyConfig()
    sections = {
        f.name: getattr(cfg, f.name)
        for f in dataclasses.fields(cfg)
        if dataclasses.is_dataclass(getattr(cfg, f.name))
    }
    assert sections and set(printed) == set(sections)
    for name, section in sections.items():
        assert set(printed[name]) == {f.name for f in dataclasses.fields(section)}, name


def test_info_quiet_still_describes_the_model(tmp_path, capsys):
    from wingrom.lti import StateSpace

    path = tmp_path / "g.npz"
    StateSpace([[-1.0, 0.0], [0.0, -2.0]], [[1.0], [1.0]], [[1.0, 1.0]]).save(path)
    assert main(["info", str(path), "--quiet", "--hsv", "2"]) == 0
    out = capsys.readouterr()
    assert "2 states, 1 inputs, 1 outputs" in out.out and out.err == ""


def test_reduce_refuses_to_replace_a_file_without_force(tmp_path, capsys):
    from wingrom.lti import StateSpace

    model = tmp_path / "g.npz"
    StateSpace([[-1.0, 0.0], [0.0, -2.0]], [[1.0], [1.0]], [[1.0, 1.0]]).save(model)
    out = tmp_path / "rom.npz"
    out.write_bytes(b"mine")
    argv = ["reduce", str(model), "--order", "1", "--method", "bt", "--out", str(out)]
    assert main(argv) == 2
    assert "--out" in capsys.readouterr().err and out.read_bytes() == b"mine"
    assert main([*argv, "--force", "--quiet"]) == 0
    assert out.read_bytes() != b"mine"
