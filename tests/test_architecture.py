"""The layout as architecture: the import contracts of pyproject.toml ``[tool.importlinter]``
(the same check ``.ci/run`` runs as ``lint-imports``), and what every module starts with."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PACKAGE = REPO / "froth"

# Function-level imports are for optional or heavy dependencies only, each
# with a one-line reason. froth.plot is the module that carries matplotlib.
OPTIONAL = (
    "matplotlib",
    "dask",
    "distributed",
    "tqdm",
    "prompt_toolkit",
    "scipy",
    "PIL",
    "fcntl",  # POSIX only (froth.fileio.locked)
    "imageio_ffmpeg",  # the movie extra (froth.plot._ffmpeg)
    "meshio",  # the export extra (froth.export)
    "h5py",  # the export extra (froth.export)
    "pandas",  # the extra `notebook` (Session.dataframe, Trajectory.dataframe)
    "tkinter",  # the live view's window (froth.interp.view), only where `show` is asked for
)
OPTIONAL_FROTH = ("froth.plot", "froth.interp.view")  # (view: matplotlib on Tk)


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


def test_function_level_imports_only_for_optional_dependencies():
    """Every other import is at the top of its module (a new one fails)."""
    found = function_level_imports()
    assert not found, f"{len(found)} function-level imports:\n" + "\n".join(found)


def test_the_numba_cache_is_keyed_by_every_kernel_source(tmp_path):
    # numba checks a cached function against its own file only, but a kernel inlines the
    # numba functions it calls from other files (rkc.run_rkc runs topology._remesh): so the
    # cache folder is named by a hash of every file with numba functions
    # (froth._numba_cache). Checked: the list is every such file, froth's kernels cache
    # there while numba's setting for everyone else's functions is left as it was, and a
    # one-byte change to any one of them (here the one least likely to be thought of)
    # changes the folder.
    import os

    import numba

    from froth import _numba_cache as nc
    from froth.kernel import newton_coo, rkc, step, topology
    from froth.mesh import primitives

    with_njit = sorted(
        str(p.relative_to(PACKAGE))
        for p in PACKAGE.rglob("*.py")
        if re.search(r"@njit|\bnjit\(", p.read_text())  # (froth.laws decorates through njit(...))
    )
    assert with_njit == sorted(nc.KERNEL_SOURCES)
    one_of_each = (
        newton_coo.hessian_coo, rkc.run_rkc, step.run_chunk, topology._remesh,
        primitives.seg_vector,
    )  # fmt: skip
    for kernel in one_of_each:
        path = kernel._cache._impl._locator.get_cache_path()  # (numba's own record of it)
        assert path.startswith(str(nc.cache_dir()))
    assert numba.config.CACHE_DIR == os.environ.get("NUMBA_CACHE_DIR", "")
    for rel in nc.KERNEL_SOURCES + nc.KERNEL_CONSTANTS:
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_bytes((PACKAGE / rel).read_bytes())
    key = nc.source_key(tmp_path)
    assert key == nc.source_key()
    path = tmp_path / "mesh/primitives.py"
    path.write_bytes(path.read_bytes() + b"\n")
    assert nc.source_key(tmp_path) != key
    # the fastmath flags and codes the kernels compile in, from a file with no numba function
    key = nc.source_key(tmp_path)
    path = tmp_path / "kernel/modes.py"
    path.write_bytes(path.read_bytes() + b"\n")
    assert nc.source_key(tmp_path) != key


def test_every_package_is_listed_for_the_wheel():
    """pyproject.toml lists the packages (froth.grammar is mapped from the top-level grammar/
    folder, which `packages.find` cannot see): a new subpackage missing from the list would be
    left out of the wheel and an installed froth would fail to import it."""
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+

    listed = set(
        tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )
    found = {
        ".".join(p.parent.relative_to(REPO).parts) for p in (REPO / "froth").rglob("__init__.py")
    }
    assert found | {"froth.grammar"} == listed
    assert sorted(p.name for p in (REPO / "grammar").glob("*.lark")) == [
        "commands.lark",
        "datafile.lark",
        "expr.lark",
    ]
    assert not list((REPO / "froth").rglob("*.lark"))  # one definition: grammar/ only
