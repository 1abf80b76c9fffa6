"""Who may import what: private modules of lti stay inside lti; benchmarks and scripts use public names.

The imports are read from the source with ``ast`` (nothing is imported), relative imports
resolved against the importing module's package.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"


def _imports(path: Path, package: str) -> list[tuple[int, str, str | None]]:
    """``(line, module, name)`` of every import in ``path`` (``name`` None for ``import m``)."""
    out: list[tuple[int, str, str | None]] = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name, None) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join([*base, node.module] if node.module else base)
            else:
                module = node.module or ""
            out += [(node.lineno, module, a.name) for a in node.names]
    return out


def _private(module: str, name: str | None) -> bool:
    parts = module.split(".") + ([name] if name else [])
    return any(p.startswith("_") and not p.startswith("__") for p in parts)


def _package(path: Path) -> str:
    """The package a module's relative imports start from (``wingrom.a`` for a/b.py)."""
    return ".".join(path.relative_to(SRC).with_suffix("").parts[:-1])


def test_no_module_outside_lti_imports_a_private_lti_module():
    bad = []
    for path in sorted((SRC / "wingrom").rglob("*.py")):
        if "lti" in path.relative_to(SRC / "wingrom").parts[:1]:
            continue
        for line, module, name in _imports(path, _package(path)):
            target = module if name is None else f"{module}.{name}"
            if target.startswith("wingrom.lti.") and _private(module, name):
                bad.append(f"{path.relative_to(ROOT)}:{line}: {target}")
    assert not bad, "private lti modules imported from outside lti:\n" + "\n".join(bad)


@pytest.mark.parametrize("folder", ["benchmarks", "scripts"])
def test_benchmarks_and_scripts_import_only_public_names(folder):
    bad = []
    for path in sorted((ROOT / folder).glob("*.py")):
        for line, module, name in _imports(path, folder):
            if module.split(".")[0] == "wingrom" and _private(module, name):
                bad.append(f"{path.relative_to(ROOT)}:{line}: {module} {name or ''}")
    assert not bad, "private wingrom names imported:\n" + "\n".join(bad)


def test_the_checker_sees_a_private_import(tmp_path):
    """The test above would catch one: a file importing a private name is reported."""
    f = tmp_path / "x.py"
    f.write_text("from wingrom.lti._hidden import a\nfrom wingrom.report.figures import _p\n")
    found = [(m, n) for _, m, n in _imports(f, "scripts") if _private(m, n)]
    assert found == [("wingrom.lti._hidden", "a"), ("wingrom.report.figures", "_p")]


def test_import_wingrom_does_not_load_matplotlib():
    """Reducing a StateSpace needs no plotting: the report layer loads on first use. Nor
    does it need ``scipy.signal`` or ``scipy.stats`` (most of SciPy, at every command's
    start): they load where a function uses them."""
    import os
    import subprocess
    import sys

    code = (
        "import sys, wingrom as wr; assert 'matplotlib' not in sys.modules, 'loaded'; "
        "heavy = [m for m in ('scipy.signal', 'scipy.stats') if m in sys.modules]; "
        "assert not heavy, heavy; "
        "wr.report.write_report; assert 'matplotlib' in sys.modules"
    )
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


#: The library's packages whose every public class is part of the package's API, and for
#: ``study`` the modules a user configures it through (its executor, ledger, plan, tasks and
#: scenario are the experiments' machinery, reached through their own modules).
_PACKAGE_MODULES = {
    "lti": None,
    "reduction": None,
    "aero": None,
    "estimation": None,
    "vision": None,
    "suppression": None,
    "study": ("config", "results"),
}


def _public_classes(package: str, modules: tuple[str, ...] | None) -> list[tuple[str, str]]:
    """``(module, class)`` of every public class defined in the package's public modules."""
    import importlib
    import inspect
    import pkgutil

    pkg = importlib.import_module(f"wingrom.{package}")
    names = modules or [m.name for m in pkgutil.iter_modules(pkg.__path__)]
    out = []
    for name in names:
        if name.startswith("_"):
            continue
        mod = importlib.import_module(f"wingrom.{package}.{name}")
        listed = getattr(mod, "__all__", None)
        for cls_name, obj in vars(mod).items():
            if cls_name.startswith("_") or not inspect.isclass(obj):
                continue
            if obj.__module__ != mod.__name__ or (listed is not None and cls_name not in listed):
                continue
            out.append((name, cls_name))
    return out


@pytest.mark.parametrize("package", sorted(_PACKAGE_MODULES))
def test_public_classes_import_from_their_package(package):
    """``from wingrom.aero import Flap``: every public class is in its package's ``__all__``."""
    import importlib

    pkg = importlib.import_module(f"wingrom.{package}")
    classes = _public_classes(package, _PACKAGE_MODULES[package])
    assert classes, f"wingrom.{package} defines no public class"
    missing = [f"{m}.{c}" for m, c in classes if c not in pkg.__all__]
    assert not missing, f"wingrom.{package}.__all__ lacks: {', '.join(missing)}"
    for module, cls in classes:
        assert getattr(pkg, cls) is getattr(
            importlib.import_module(pkg.__name__ + "." + module), cls
        )


@pytest.mark.parametrize("package", sorted(_PACKAGE_MODULES))
def test_every_name_in_all_exists(package):
    import importlib

    pkg = importlib.import_module(f"wingrom.{package}")
    assert [n for n in pkg.__all__ if not hasattr(pkg, n)] == []


def test_flap_imports_from_aero():
    from wingrom.aero import Flap
    from wingrom.aero.flaps import Flap as FlapFromModule

    assert Flap is FlapFromModule
