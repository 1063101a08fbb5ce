"""The package's shape: its layering, its light import, its public names and errors."""

from __future__ import annotations

import importlib
import inspect
import os
import pkgutil
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path
from types import ModuleType

import pytest

import knotloom
from knotloom import KnotloomError

ROOT = Path(__file__).resolve().parents[1]
SRC = Path(knotloom.__file__).resolve().parent

PUBLIC = {
    "read_knot", "Code", "weave", "best_weave", "Weave", "realise", "Diagram", "lay_out",
    "Layout", "plan", "Plan", "untangle", "verify_curve", "read_curve", "Verification",
    "identify", "KnotloomError",
}  # fmt: skip


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(SRC.parent), env.get("PYTHONPATH")) if p)
    return env


def _modules() -> list[ModuleType]:
    names = [knotloom.__name__]
    names += [m.name for m in pkgutil.walk_packages(knotloom.__path__, "knotloom.")]
    return [importlib.import_module(name) for name in names]


def test_import_contracts_are_kept() -> None:
    lint = shutil.which("lint-imports")
    if lint is None:
        pytest.fail("lint-imports (import-linter) is not installed")
    contracts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    n = len(contracts["contracts"])
    run = subprocess.run(
        [lint], cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=300, check=False
    )
    out = run.stdout + run.stderr
    assert run.returncode == 0, out
    assert re.search(rf"Contracts: {n} kept, 0 broken", out), out
    assert out.count(" KEPT") == n and "BROKEN" not in out, out


def test_importing_the_library_loads_no_simulator_or_plotting() -> None:
    code = (
        "import sys, knotloom, knotloom.knots, knotloom.verify\n"
        "heavy = sorted(m for m in ('mujoco', 'matplotlib', 'plotly')\n"
        "               if any(k == m or k.startswith(m + '.') for k in sys.modules))\n"
        "print(knotloom.__file__)\n"
        "print(','.join(heavy))\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], env=_env(), capture_output=True, text=True, check=True
    )
    where, heavy = run.stdout.splitlines()
    assert Path(where).resolve().parent == SRC
    assert heavy == "", f"import knotloom loaded {heavy}"


def test_top_level_names() -> None:
    assert set(knotloom.__all__) >= PUBLIC
    for name in knotloom.__all__:
        assert getattr(knotloom, name) is not None, name


def test_every_exception_derives_from_knotloom_error() -> None:
    found = []
    for module in _modules():
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if issubclass(cls, BaseException) and cls.__module__ == module.__name__:
                found.append(cls)
                assert issubclass(cls, KnotloomError), f"{cls.__module__}.{cls.__qualname__}"
    assert KnotloomError in found and len(found) > 1


def test_every_module_declares_its_public_names() -> None:
    missing = []
    for module in _modules():
        names = getattr(module, "__all__", None)
        if names is None:
            missing.append(module.__name__)
            continue
        for name in names:
            assert hasattr(module, name), f"{module.__name__}.__all__ names {name}"
    assert not missing, f"no __all__ in {', '.join(missing)}"


def test_no_module_imports_itself_round_a_cycle() -> None:
    # grimp is import-linter's own graph; it sees imports inside functions too
    import grimp

    graph = grimp.build_graph("knotloom")
    cycles = [
        (a, b)
        for a in sorted(graph.modules)
        for b in graph.find_modules_directly_imported_by(a)
        if graph.chain_exists(importer=b, imported=a)
    ]
    assert not cycles, f"import cycles through {cycles[:5]}"
