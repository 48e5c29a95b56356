"""The package's import rules (docs/DESIGN.md "Import rules"): no stage imports a later one."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import emgsim

PACKAGE = Path(emgsim.__file__).resolve().parent
#: Modules every part of the package may import: the package root and its foundation modules.
FOUNDATION = {
    "emgsim",
    "emgsim.errors",
    "emgsim.datafiles",
    "emgsim.config",
    "emgsim.resources",
    "emgsim.yamlio",
    "emgsim.startup",
}
#: Subpackage (or top-level module) -> the other parts of emgsim it may import (besides FOUNDATION).
ALLOWED: dict[str, set[str]] = {
    "__init__": set(),  # the package root (emgsim/__init__.py)
    "errors": set(),
    "datafiles": set(),
    "resources": set(),
    "yamlio": set(),
    "startup": set(),
    "config": set(),
    "reference": set(),
    "emg": set(),
    "biomech": set(),
    "study": {"emg", "biomech", "reference"},
    "report": {"study", "emg", "biomech", "reference"},
    "synth": {"emg", "biomech", "study"},
    "pipeline": {"emg", "biomech", "study", "report", "reference", "synth"},
    "cli": {"emg", "biomech", "study", "report", "reference", "synth", "pipeline"},
}


def _part(module: str) -> str:
    """``emgsim.study.mqi`` -> ``study``; ``emgsim`` -> ``""``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _imports(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names if a.name.split(".")[0] == "emgsim"]
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "emgsim":
            names = [f"{node.module}.{a.name}" for a in node.names]
            # `from emgsim.report import figures` imports a module; `from emgsim.x import name` the module x
            found += [
                (
                    node.lineno,
                    n
                    if (PACKAGE / Path(*n.split(".")[1:])).with_suffix(".py").exists()
                    or (PACKAGE / Path(*n.split(".")[1:])).is_dir()
                    else node.module,
                )
                for n in names
            ]
    return found


MODULES = sorted(p for p in PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_module_imports_a_later_stage(path: Path) -> None:
    own = _part("emgsim." + ".".join(path.relative_to(PACKAGE).with_suffix("").parts))
    assert own in ALLOWED, f"{path}: part {own!r} has no import rule in docs/DESIGN.md"
    bad = [
        f"line {line}: {name}"
        for line, name in _imports(path)
        if name not in FOUNDATION and _part(name) != own and _part(name) not in ALLOWED[own]
    ]
    assert not bad, f"{path.relative_to(PACKAGE)} ({own}) may import only {sorted(ALLOWED[own])}: {bad}"


def test_each_stage_is_a_folder_with_a_docstring() -> None:
    for stage in ("emg", "biomech", "study", "report", "synth", "pipeline"):
        init = PACKAGE / stage / "__init__.py"
        assert init.is_file(), stage
        doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8")))
        assert doc and "import" in doc, f"{init}: a docstring saying what the stage owns and may import"


def test_every_error_class_is_an_emgsim_error() -> None:
    """One error hierarchy (issue 15): every exception class the package defines derives from EmgsimError,
    so the workflow's runner turns it into one clear line instead of a traceback."""
    import importlib
    import inspect
    import pkgutil

    import emgsim
    from emgsim.errors import EmgsimError

    found = {}
    for info in pkgutil.walk_packages(emgsim.__path__, prefix="emgsim."):
        if info.name == "emgsim.biomech.opensim_reference":  # imports opensim (own process); defines no error
            continue
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if inspect.isclass(obj) and issubclass(obj, BaseException) and obj.__module__ == info.name:
                found[f"{info.name}.{name}"] = obj
    private = {
        k for k in found if k.rsplit(".", 1)[1].startswith("_")
    }  # internal control flow, never raised out
    strays = sorted(k for k, cls in found.items() if k not in private and not issubclass(cls, EmgsimError))
    assert len(found) >= 15, sorted(found)
    assert strays == [], strays
