"""The house (docs that say what the code does, no dead code): the statements a newcomer reads
agree with the code, and what was removed stays removed.

Each test reads the tree as it is, so a stale citation or a dead helper that comes back fails
here, not in a reader's head."""

from __future__ import annotations

import ast
import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
TEXT = (".py", ".md", ".froth", ".toml", ".lark", ".fe", ".txt", ".cfg", ".yml", ".yaml")


def tracked_text() -> dict[str, str]:
    """Every tracked text file of the repository (path -> text); untracked scratch is not
    the repository. Outside a git checkout (a wheel), the package's own files."""
    try:
        out = subprocess.run(
            ["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True
        ).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        pytest.skip(
            "not a git checkout: the repository's files are not all here", allow_module_level=True
        )
    files = {}
    for rel in out:
        path = REPO / rel
        if (rel.endswith(TEXT) or rel == ".ci/run") and path.is_file():
            files[rel] = path.read_text(encoding="utf-8", errors="replace")
    return files


FILES = tracked_text()
# this file names what it forbids, so it is the one file the searches leave out
SELF = str(Path(__file__).resolve().relative_to(REPO))


def hits(pattern: str, flags=0) -> list[str]:
    rx = re.compile(pattern, flags)
    return [
        f"{rel}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)!r}"
        for rel, text in FILES.items()
        if rel != SELF
        for m in rx.finditer(text)
    ]


def test_no_issue_numbers_are_cited():
    # the issues are not in the repository: a citation "issue 7" tells a reader nothing, so
    # each says what it meant (a doc page, a reason) instead; the count is exact: zero
    assert hits(r"\bissues?[\s#]*\d+", re.I) == []


def test_no_module_that_no_longer_exists_is_cited():
    # froth.dynamics became froth.kernel.protocols and froth/reference.py
    # froth/kernel/reference.py; neither old name may remain in code, docs or imports
    assert hits(r"froth[./]dynamics\b|protocols as dynamics|froth/reference\.py") == []


def test_style_md_exists_and_its_citations_name_its_items():
    style = REPO / "docs" / "STYLE.md"
    items = {int(n) for n in re.findall(r"^(\d+)\. ", style.read_text(), flags=re.M)}
    # docs/STYLE.md numbers its habits 1..8; every "docs/STYLE.md, N" in the tree names one
    assert items == set(range(1, 9))
    cited = {int(n) for n in re.findall(r"docs/STYLE\.md, (\d+)", "\n".join(FILES.values()))}
    assert cited and cited <= items, cited - items
    # and nothing cites a bare STYLE.md (the one that was never in the repository)
    assert hits(r"(?<![/\w])STYLE\.md") == []


@pytest.mark.parametrize(
    "name",
    [
        r"def same_file\b",  # froth/fileio.py: no caller
        r"def read_limited\b",  # froth/fileio.py: no caller
        r"\bELEMENT_KINDS\b",  # froth/interp/elements.py: never read
        r"\bkernel_available\b",  # tests/conftest.py: always True
        r"\bneeds_kernel\b",  # tests/conftest.py: a no-op decorator
    ],
)
def test_dead_code_stays_removed(name):
    # removed as dead (grep of the whole tree found no reader); none may come back unread
    assert hits(name) == []


def test_topology_defines_one_lattice_wrap():
    # the numpy _lattice_wrap was shadowed by the numba one defined after it: one definition
    text = FILES["froth/kernel/topology.py"]
    assert len(re.findall(r"^def _lattice_wrap\(", text, flags=re.M)) == 1


def test_run_rkc_takes_no_unread_step():
    # Run._run_rkc chose its own step (accuracy or the set dt) and never read a dt argument
    import inspect

    from froth.kernel.run import Run

    assert "dt" not in inspect.signature(Run._run_rkc).parameters


def test_rkc_docstring_quotes_the_measured_stability_interval():
    from froth.kernel import chebyshev, rkc

    beta = chebyshev.stability_length(400) / 400**2  # the large-s limit of beta(s) / s^2
    doc = rkc.__doc__
    grows = float(re.search(r"grows as (\d\.\d+) s\^2", doc).group(1))
    cost = float(re.search(r"sqrt\((\d\.\d+) h rho\)", doc).group(1))
    # quoted to two digits: 0.59 against 0.5919 (EPS_DAMP = 1), and s = sqrt(h rho / beta)
    # = sqrt(1.69 h rho); half a unit of the last digit quoted is the rounding allowed
    assert abs(grows - beta) <= 0.005
    assert abs(cost - 1.0 / beta) <= 0.005


def test_pairwise_exchange_limit_is_the_documented_formula():
    # docs/physics.md: the pairwise exchange's forward-Euler limit is
    # 1 / (4 D_m E_hat max_s gamma_eq,s / m_s), m_s the segment's mass (its length floored at
    # l_min / 2). Computed here from the foam's arrays, independently of froth.kernel.limits;
    # the two agree to rounding (1e-12 relative: the same few floating-point operations)
    from froth.kernel import limits
    from froth.mesh.generate import voronoi
    from froth.mesh.geometry import seg_lengths
    from froth.settings import Settings

    foam, _ = voronoi(12, seed=2, area=0.09)
    s = Settings(progress=False)
    gamma0 = np.repeat(foam.film_tension, np.diff(foam.film_start))
    ln = seg_lengths(foam)
    # m_s with the length floored: Gamma_s max(l_s, l_min / 2), Gamma_s = m_s / l_s (a raw
    # Voronoi foam has segments shorter than l_min / 2, so the floor is exercised)
    assert ln.min() < 0.5 * s.l_min
    floored_mass = foam.seg_mass / ln * np.maximum(ln, 0.5 * s.l_min)
    c = np.max(gamma0 / floored_mass)
    documented = 1.0 / (4.0 * limits.d_m(foam, s) * s.E_hat * c)
    assert limits.stability_limits(foam, s).exchange == pytest.approx(documented, rel=1e-12)
    # the statement it replaced, 2 l_min / (3 D_m E_hat gamma_eq), is not this limit (here
    # more than 2x off): the test tells the two apart
    old = 2.0 * s.l_min / (3.0 * limits.d_m(foam, s) * s.E_hat)
    assert abs(math.log(old / documented)) > math.log(2.0)


def test_readme_layout_names_every_module():
    # the README's layout is the map a newcomer reads first: every package and module of
    # froth/ (but __init__ and caches) appears in it
    readme = FILES["README.md"]
    layout = readme[readme.index("## Layout") : readme.index("## Dependencies")]
    names = sorted(
        p.name
        for p in (REPO / "froth").iterdir()
        if p.name not in ("__init__.py", "__pycache__", "grammar")
        and (p.is_dir() or p.suffix == ".py")
    )
    missing = [n for n in names if f"froth/{n}" not in layout]
    assert missing == []


def test_the_archived_lab_logs_are_linked_from_their_pages():
    # the dated sections left docs/performance.md and docs/physics.md for docs/archive/; each
    # page links its log and the log exists, so nothing measured was lost
    for page, log in (("performance", "performance-log"), ("physics", "physics-log")):
        assert (REPO / "docs" / "archive" / f"{log}.md").is_file()
        assert f"docs/archive/{log}.md" in FILES[f"docs/{page}.md"]
    # and the main performance page keeps no dated "Latest/Before/Earlier" lab-log section
    heads = re.findall(r"^###? (?:Latest|Before|Earlier):", FILES["docs/performance.md"], re.M)
    assert heads == []


@pytest.mark.parametrize("name", ["dt", "dt_max", "record_every"])
def test_time_step_settings_help_covers_both_integrators(name):
    # the help of these three once described forward Euler only; each now says what rkc (the
    # default) does with it as well as what explicit does
    from froth.settings import REGISTRY

    help_text = REGISTRY[name].doc
    assert "rkc" in help_text and "explicit" in help_text, help_text


def test_paper_oscillation_driver_groups_by_panel():
    # scripts/paper/oscillation.py's by_combo (the table of Figs. 9 and 11 by (E_hat, mu_hat)
    # panel): rows are selected exactly, in the order of the combos, absent ones left out
    import sys

    sys.path.insert(0, str(REPO / "scripts" / "paper"))
    try:
        import oscillation as osc
    finally:
        sys.path.pop(0)
    cols = {
        "E_hat": [1.0, 1.0, 2.0],
        "mu_hat": [1.0, 1.0, 1.0],
        "omega": [0.3, 1.0, 0.3],
        "G1": [0.5, 0.4, 0.6],
        "n_seeds": [1, 1, 1],
        "t1_per_cycle": [0.0, 2.0, 1.0],
    }
    out = osc.by_combo(cols, [(2.0, 1.0), (1.0, 1.0), (1.0, 0.5)], "omega", ("G1",))
    assert list(out) == ["E=2,mu=1", "E=1,mu=1"]  # (1, 0.5) ran no case
    assert out["E=1,mu=1"]["omegas"].tolist() == [0.3, 1.0]
    assert out["E=1,mu=1"]["G1"].tolist() == [0.5, 0.4]
    assert out["E=2,mu=1"]["G1"].tolist() == [0.6]
    one = {k: v[:2] for k, v in cols.items()}  # one (E_hat, mu_hat), as in Figs. 8 and 10
    assert osc.by_value(one, "omega", ("G1",)) == {
        "0.3": {"G1": 0.5, "t1_per_cycle": 0.0, "n_seeds": 1},
        "1": {"G1": 0.4, "t1_per_cycle": 2.0, "n_seeds": 1},
    }


DOC_PAGES = {rel: text for rel, text in FILES.items() if rel.endswith(".md")}


def _resolves(name: str) -> bool:
    """``froth.a.b.c``: the longest importable module prefix, then attributes."""
    import importlib

    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for attr in parts[i:]:
            if not hasattr(obj, attr):
                return False
            obj = getattr(obj, attr)
        return True
    return False


def test_every_python_name_a_doc_page_cites_exists():
    # docs cited froth.dynamics, froth.generate, froth.build, froth.geometry after the modules
    # moved; every dotted froth name in a Markdown page must import (module, then attributes)
    rx = re.compile(r"(?<![\w/.])froth(?:\.[A-Za-z_]\w*)+")
    cited = {m.group(0): rel for rel, text in DOC_PAGES.items() for m in rx.finditer(text)}
    names = {n for n in cited if not n.endswith((".py", ".md", ".froth", ".fe", ".lark"))}
    assert len(names) >= 30  # the pages cite 36 today: the search itself works
    missing = sorted(f"{cited[n]}: {n}" for n in names if not _resolves(n))
    assert missing == []


def test_every_repository_path_a_doc_page_cites_exists():
    # a page that cites froth/reference.py (now froth/kernel/reference.py) sends a reader
    # nowhere; NAME and figN are the pages' placeholders, not paths
    rx = re.compile(
        r"(?<![\w/.-])((?:froth|bench|scripts|tests|docs|grammar)/[\w./-]*\w\.(?:py|md|lark|froth))"
    )
    cited = {m.group(1): rel for rel, text in DOC_PAGES.items() for m in rx.finditer(text)}
    assert len(cited) > 50
    missing = sorted(
        f"{rel}: {p}"
        for p, rel in cited.items()
        if not (REPO / p).exists() and "NAME" not in p and "figN" not in p
    )
    assert missing == []


def test_every_kernel_and_mesh_name_a_doc_page_cites_exists():
    # the pages also cite functions by their module's short name (`stiffness.spectral_radius`,
    # `protocols.settle`): docs/equilibrium.md described a `minimize.gas_constants` that had
    # become `limits.gas_constants`; every such name must exist in its module
    import importlib

    short = {
        "kernel": (
            "protocols",
            "rkc",
            "topology",
            "step",
            "limits",
            "minimize",
            "reference",
            "ode",
            "chebyshev",
            "stiffness",
            "pressures",
            "control",
            "events",
            "work",
            "modes",
            "run",
            "run_state",
            "run_rkc",
            "run_explicit",
            "step_choice",
            "settle",
            "equilibria",
        ),  # fmt: skip
        "mesh": ("geometry", "generate", "build", "writers", "primitives", "validate"),
    }
    modules = {
        m: importlib.import_module(f"froth.{pkg}.{m}") for pkg, ms in short.items() for m in ms
    }
    rx = re.compile(r"`(?:froth\.(?:kernel|mesh)\.)?(" + "|".join(modules) + r")\.([A-Za-z_]\w*)")
    cited = {
        (m.group(1), m.group(2)): rel
        for rel, text in DOC_PAGES.items()
        for m in rx.finditer(text)
        if m.group(2) not in ("py", "md")
    }
    assert len(cited) >= 20  # 29 today: the search itself works
    missing = sorted(
        f"{rel}: {m}.{a}" for (m, a), rel in cited.items() if not hasattr(modules[m], a)
    )
    assert missing == []


# ------------------------------------------------------------------ rooms a newcomer can hold
MAX_MODULE_LINES = 1000
# the modules of froth/ still over MAX_MODULE_LINES: an allow-list that may only shrink; a
# module that falls under the bar leaves the list, and none may join it. (Empty since the
# kernel's two, rkc.py and protocols.py, were split along their seams.)
OVER_THE_BAR: set[str] = set()


def module_lines() -> dict[str, int]:
    """Every tracked module of froth/ (path -> its number of lines, as wc -l counts them)."""
    return {
        rel: text.count("\n")
        for rel, text in FILES.items()
        if rel.startswith("froth/") and rel.endswith(".py")
    }


def test_no_module_of_the_interpreter_or_the_language_is_over_1000_lines():
    # interp/commands.py (2,208 lines), interp/interpreter.py (1,379) and lang/datafile.py
    # (1,621) were split along their seams; the bar is exact, as the issue set it
    lines = module_lines()
    ours = {rel: n for rel, n in lines.items() if rel.startswith(("froth/interp/", "froth/lang/"))}
    assert len(ours) >= 30  # the search itself works: froth/interp and froth/lang have 38 today
    assert {rel: n for rel, n in ours.items() if n > MAX_MODULE_LINES} == {}


def test_the_modules_over_1000_lines_are_exactly_the_allow_list():
    over = {rel for rel, n in module_lines().items() if n > MAX_MODULE_LINES}
    joined = sorted(over - OVER_THE_BAR)
    assert joined == [], f"over {MAX_MODULE_LINES} lines: split them ({joined})"
    left = sorted(OVER_THE_BAR - over)
    assert left == [], f"now under {MAX_MODULE_LINES} lines: remove them from OVER_THE_BAR ({left})"


def test_every_package_of_froth_is_in_the_wheel():
    # pyproject lists the packages (froth.grammar is mapped from grammar/), so a new package
    # such as froth.interp.commands must be added there or `pip install .` ships without it
    # (read without tomllib, which Python 3.10 lacks: the list is one `packages = [...]`)
    block = re.search(r"^packages = \[(.*?)\]", FILES["pyproject.toml"], re.M | re.S).group(1)
    listed = set(re.findall(r'"([\w.]+)"', block))
    assert {"froth", "froth.grammar"} <= listed  # the search itself works
    packages = {
        rel[: -len("/__init__.py")].replace("/", ".")
        for rel in FILES
        if rel.startswith("froth/") and rel.endswith("/__init__.py")
    }
    assert "froth.interp.commands" in packages
    assert packages - listed == set()


def test_the_commands_are_grouped_as_help_lists_them():
    # froth/interp/commands/ has one module per group; each command's function (with its help
    # text, its docstring) is defined in its group's module, voronoi with the generators
    from froth.interp.commands import COMMANDS

    groups = {
        "files": {"load", "dump", "include"},
        "generators": {"voronoi", "honeycomb"},
        "dynamics": {"relax", "shear", "oscillate"},
        "measurement": {"stress", "info", "energy", "areas", "t1"},
        "output": {"record", "checkpoint", "movie", "show", "plot"},
        "analysis": {"modulus", "yield", "moduli"},
    }
    for group, names in groups.items():
        for name in names:
            assert COMMANDS[name].func.__module__ == f"froth.interp.commands.{group}", name
    assert COMMANDS["foreach"].func.__module__ == "froth.interp.commands.language"


# ------------------------------------------------------------------ the paper scripts
PAPER = REPO / "scripts" / "paper"
OSCILLATION_FIGURES = ("fig8", "fig9", "fig10", "fig11")


def _paper_tree(name: str):
    import ast

    return ast.parse((PAPER / f"{name}.py").read_text(encoding="utf-8"))


def _imported(tree) -> set[str]:
    import ast

    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            out.add(node.module)
    return out


def _called(tree) -> set[str]:
    """Dotted names called, `osc.drive(...)` -> "osc.drive"."""
    import ast

    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name):
                out.add(f"{f.value.id}.{f.attr}")
            elif isinstance(f, ast.Name):
                out.add(f.id)
    return out


@pytest.mark.parametrize("fig", OSCILLATION_FIGURES)
def test_the_oscillation_figures_run_through_the_shared_driver(fig):
    # Figs. 8-11 repeated each other's run loop and kept their own recorder; now each imports
    # scripts/paper/oscillation.py and runs its cases with osc.drive, and none drives the
    # kernel, records rows or writes a CSV itself
    tree = _paper_tree(fig)
    assert "oscillation" in _imported(tree)
    assert "osc.drive" in _called(tree)
    assert (
        _imported(tree) & {"froth.kernel", "froth.kernel.protocols", "froth.record", "csv"} == set()
    )


def test_the_paper_scripts_record_through_froth_s_recorder():
    # the one recorder is froth.record.Recorder, made by the two drivers (common.sheared_run
    # for the shears of Figs. 3-7, oscillation.oscillation_run for Figs. 8-11) and given to
    # the kernel's protocol; no script keeps a class with the recorder protocol's row()
    import ast

    makers, rows = set(), []
    for path in sorted(PAPER.glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        if "Recorder" in _called(tree):
            makers.add(path.stem)
        rows += [
            f"{path.stem}.{c.name}"
            for c in ast.walk(tree)
            if isinstance(c, ast.ClassDef)
            and any(isinstance(f, ast.FunctionDef) and f.name == "row" for f in c.body)
        ]
    assert makers == {"common", "oscillation"}
    assert rows == []
    assert "protocols.shear" in _called(_paper_tree("common"))
    assert "protocols.oscillate" in _called(_paper_tree("oscillation"))
    # and the shear figures shear through common.sheared_run, not the kernel
    for name in ("fig3", "variants", "disagreements"):
        tree = _paper_tree(name)
        assert "common.sheared_run" in _called(tree), name
        assert "protocols.shear" not in _called(tree), name


def test_the_paper_scripts_define_each_shared_helper_once():
    # log, save, the settings of a run and the repository's path were written three times
    # (fig3, variants, oscillation); each is defined once, in scripts/paper/common.py, and
    # Settings are made only there
    import ast

    defined: dict[str, list[str]] = {}
    settings_made = set()
    for path in sorted(PAPER.glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in tree.body:
            names = []
            if isinstance(node, ast.FunctionDef):
                names = [node.name]
            elif isinstance(node, ast.Assign):
                names = [t.id for t in node.targets if isinstance(t, ast.Name)]
            for n in names:
                if n in ("log", "save", "REPO", "FIGURES"):
                    defined.setdefault(n, []).append(path.stem)
        if "Settings" in _called(tree):
            settings_made.add(path.stem)
    # fig3's log is functools.partial(common.log, "fig3"): a name bound, not a copy
    assert defined == {
        "log": ["common", "fig3"],
        "save": ["common"],
        "REPO": ["common"],
        "FIGURES": ["common"],
    }
    assert "def log" not in (PAPER / "fig3.py").read_text(encoding="utf-8")
    assert settings_made == {"common"}


MAX_PARAMETERS = 12


def test_no_function_of_froth_takes_more_than_12_parameters():
    # the kernels took their state by position (run_rkc 25 arguments and a 17-tuple back,
    # run_chunk 15, the T1 swaps 13-18): they take named tuples now (rkc.Span, T1Rules, Logs,
    # Outcome; step.Chunk; foam.Films; reference.Model). Counted as a reader counts them:
    # every parameter but self/cls, *args and **kwargs one each
    over = []
    for rel, text in FILES.items():
        if not (rel.startswith("froth/") and rel.endswith(".py")):
            continue
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = node.args
                names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
                n = len(names) + bool(a.vararg) + bool(a.kwarg)
                n -= bool(names) and names[0] in ("self", "cls")
                if n > MAX_PARAMETERS:
                    over.append(f"{rel}:{node.lineno} {node.name} ({n})")
    assert over == []
