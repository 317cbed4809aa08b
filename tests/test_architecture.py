"""The layout as architecture: the import contracts of pyproject.toml ``[tool.importlinter]``
(the same check ``.ci/run`` runs as ``lint-imports``), and what every module starts with."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PACKAGE = REPO / "froth"

# Function-level imports are for optional or heavy dependencies only (issue 9, item 2), each
# with a one-line reason. froth.plot is the module that carries matplotlib.
OPTIONAL = (
    "matplotlib",
    "dask",
    "distributed",
    "tqdm",
    "prompt_toolkit",
    "scipy",
    "traceback",
    "PIL",
)
OPTIONAL_FROTH = ("froth.plot",)


def modules() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def test_import_contracts():
    """Every contract in pyproject.toml holds (lint-imports exits 0)."""
    pytest.importorskip("importlinter", reason='pip install -e ".[test]" (import-linter)')
    from importlinter.cli import lint_imports

    code = lint_imports(config_filename=str(REPO / "pyproject.toml"), no_cache=True, no_logo=True)
    assert code == 0, "lint-imports found a broken contract: its report is in the output above"


@pytest.mark.parametrize("path", modules(), ids=lambda p: str(p.relative_to(REPO)))
def test_module_says_what_it_is_for(path):
    """Every module opens with a docstring."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    assert ast.get_docstring(tree), f"{path.relative_to(REPO)} has no module docstring"


def function_level_imports() -> list[str]:
    """``path: module`` of every import inside a function that is not an optional dependency."""
    found = []
    for path in modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for sub in ast.walk(node):
                if isinstance(sub, ast.ImportFrom) and sub.module == "froth":
                    names = [f"froth.{a.name}" for a in sub.names]
                elif isinstance(sub, ast.ImportFrom):
                    names = [sub.module or ""]
                elif isinstance(sub, ast.Import):
                    names = [a.name for a in sub.names]
                else:
                    continue
                for name in names:
                    if name.split(".")[0] not in OPTIONAL and name not in OPTIONAL_FROTH:
                        found.append(f"{path.relative_to(REPO)}: {name}")
    return sorted(set(found))


# What is left of issue 9 item 2: function-level imports still to move to the top of their
# module (none of them is a cycle any more: lint-imports has no ignored import). froth/sweep/,
# froth/cli_main.py, interpreter <-> commands and session -> interpreter are gone from here.
# Delete an entry when its import moves; a new function-level import fails the test below.
KNOWN = {
    "froth/__init__.py: froth.lang.datafile",
    "froth/__init__.py: froth.mesh.generate",
    "froth/fileio.py: fcntl",
    "froth/interp/cli.py: froth.__version__",
    "froth/interp/cli.py: froth.fileio",
    "froth/interp/cli.py: froth.interp.commands",
    "froth/interp/cli.py: froth.interp.interpreter",
    "froth/interp/cli.py: froth.interp.repl",
    "froth/interp/cli.py: froth.interp.session",
    "froth/interp/cli.py: froth.lang",
    "froth/interp/commands.py: froth.interp.elements",
    "froth/interp/commands.py: froth.kernel",
    "froth/interp/commands.py: froth.kernel.protocols",
    "froth/interp/commands.py: froth.lang",
    "froth/interp/commands.py: froth.settings",
    "froth/interp/elements.py: froth.kernel.protocols",
    "froth/interp/interpreter.py: froth.lang",
    "froth/interp/interpreter.py: importlib.resources",
    "froth/interp/repl.py: froth.__version__",
    "froth/interp/repl.py: froth.interp.commands",
    "froth/interp/repl.py: froth.interp.interpreter",
    "froth/interp/repl.py: froth.interp.session",
    "froth/interp/repl.py: froth.interp.signals",
    "froth/interp/repl.py: froth.settings",
    "froth/interp/session.py: froth.analysis",
    "froth/interp/session.py: froth.kernel",
    "froth/interp/session.py: froth.lang",
    "froth/interp/session.py: froth.mesh",
    "froth/interp/session.py: froth.record",
    "froth/kernel/reference.py: numpy.polynomial",
    "froth/lang/datafile.py: importlib.resources",
    "froth/mesh/build.py: froth.mesh.geometry",
    "froth/plot.py: froth.analysis",
    "froth/plot.py: froth.mesh.geometry",
    "froth/plot.py: shutil",
}


def test_no_new_function_level_imports():
    """Function-level imports only for optional dependencies, or one of those still KNOWN."""
    new = [f for f in function_level_imports() if f not in KNOWN]
    assert not new, f"{len(new)} new function-level imports (import at the top):\n" + "\n".join(new)


@pytest.mark.xfail(
    reason="issue 9 item 2: the KNOWN function-level imports are still to move", strict=False
)
def test_function_level_imports_only_for_optional_dependencies():
    found = function_level_imports()
    assert not found, f"{len(found)} function-level imports:\n" + "\n".join(found)
