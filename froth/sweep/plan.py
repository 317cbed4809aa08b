"""The runs of a sweep: the template, the grid x seeds, each run's key; the --grid/--seeds specs.

A grid value reaches its run as ``froth run --set``/``--var`` pass theirs: a grid name that is
a setting (``E_hat``, ``integrator``, ...) is set on the run's Session before the script
runs; any other name, and ``seed``, is a script variable (a number). The script itself is
never rewritten, so ``{ }`` blocks and comments are the script's own.

The ``{NAME}`` placeholders of earlier versions (text substituted into the script) still
work, deprecated (``run_sweep`` says so): a ``{NAME}`` whose NAME is a grid name or ``seed``
is filled with the value's text outside comments, so ``set E_hat {E_hat}`` and
``record "r_{seed}.csv"`` run as before; any other ``{word}`` is a block.
"""

from __future__ import annotations

import hashlib
import io
import itertools
import json
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from froth.errors import FrothError
from froth.interp.commands import canonical
from froth.interp.interpreter import variable_value
from froth.interp.session import Session
from froth.settings import REGISTRY

PLACEHOLDER = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
# a string (placeholders in it are filled: file names), a comment (left alone), a placeholder
_LEXEME = re.compile(
    r"(\"[^\"\n]*\"|'[^'\n]*')|(//[^\n]*|/\*[\s\S]*?(?:\*/|\Z))|\{([A-Za-z_][A-Za-z0-9_]*)\}"
)


def load_template(template: str | os.PathLike) -> tuple[str, str, str | None]:
    """(text, name, directory) of a template given as a path or as script text.

    A ``PathLike``, or a one-line string naming an existing file, is read; a one-line
    string ending in ``.froth`` that names no file is an error; anything else is text.
    ``directory`` (for relative ``include``) is the file's directory, or None for text.
    """
    if isinstance(template, os.PathLike) or (
        isinstance(template, str) and "\n" not in template and os.path.isfile(template)
    ):
        path = Path(template)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as err:
            raise FrothError(f"cannot read template '{path}': {err.strerror or err}") from None
        return text, str(path), str(path.resolve().parent)
    if not isinstance(template, str):
        raise FrothError(f"a template is a path or script text, not {type(template).__name__}")
    if "\n" not in template and template.strip().lower().endswith(".froth"):
        raise FrothError(f"template file '{template}' not found")
    return template, "<template>", None


def placeholders(text: str) -> list[str]:
    """The ``{NAME}`` names of a template outside its comments, in order of first appearance
    (blocks such as ``repeat 3 {info}`` too: a name is a placeholder only if it is a grid
    name or ``seed``)."""
    found: list[str] = []
    for m in _LEXEME.finditer(text):
        if m.group(1):
            found += PLACEHOLDER.findall(m.group(1))
        elif m.group(3):
            found.append(m.group(3))
    return list(dict.fromkeys(found))


def fill(text: str, values: dict[str, str]) -> str:
    """The template with every ``{NAME}`` of ``values`` replaced by ``values[NAME]``, outside
    comments (the deprecated placeholders; other ``{word}`` are left: blocks)."""

    def in_string(m: re.Match) -> str:
        name = m.group(1)
        return values[name] if name in values else m.group(0)

    def repl(m: re.Match) -> str:
        if m.group(1):
            return PLACEHOLDER.sub(in_string, m.group(1))
        if m.group(2):
            return m.group(2)
        return values[m.group(3)] if m.group(3) in values else m.group(0)

    return _LEXEME.sub(repl, text)


def value_text(value: object) -> str:
    """How a grid value is written into the script (and into the CSV)."""
    if isinstance(value, float):  # numpy floats too: their repr is not a number
        return repr(float(value))
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # numpy scalars
        value = value.item()
    return str(value).strip()


def run_key(template_text: str, settings: dict[str, str], seed: int) -> str:
    """sha256 of (template text, sorted settings, seed): a run's identity across reruns."""
    blob = json.dumps(
        {"template": template_text, "settings": sorted(settings.items()), "seed": int(seed)},
        sort_keys=True,
        ensure_ascii=True,
    )
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class Run:
    """One point of the grid: settings (name -> text) in grid order, seed, key, the script,
    and ``inputs``: (kind, name, value) given to its Session before the script runs, kind
    ``set`` (a setting, value its text) or ``var`` (a script variable, value a float)."""

    index: int
    settings: dict[str, str]
    values: dict[str, object]  # the grid values as given (for the returned rows)
    seed: int
    key: str
    script: str
    inputs: tuple[tuple[str, str, object], ...] = ()


@dataclass(frozen=True)
class _Uses:
    """What a script does with names: reads (variables in expressions), assigns (``x =``,
    loop variables), sets (``set NAME``), and whether it includes or loads other files."""

    reads: frozenset[str]
    assigns: frozenset[str]
    sets: frozenset[str]
    opens: bool


def _uses(script: str, name: str) -> _Uses:
    """Parse and statically check ``script`` (a template that does not parse, or names an
    unknown command or setting, is refused before anything runs)."""
    session = Session(out=io.StringIO(), err=io.StringIO())
    tree = session.interpreter.check_text(script, name)
    reads, assigns, sets, opens = set(), set(), set(), False
    for node in tree.iter_subtrees():
        kids = node.children
        if node.data == "expr__name":
            reads.add(str(kids[0]))
        elif node.data in ("assign", "for", "for_range") and kids and kids[0] is not None:
            assigns.add(str(kids[0]))
        elif node.data == "set" and kids and kids[0] is not None:
            sets.add(str(kids[0]).lower())
        elif node.data in ("include", "load"):
            opens = True
    return _Uses(frozenset(reads), frozenset(assigns), frozenset(sets), opens)


def _kind(name: str) -> str:
    """``set`` for a setting's name (any case), ``var`` for a script variable."""
    return "set" if name.lower() in REGISTRY else "var"


def legacy_placeholders(template_text: str, names: Sequence[str]) -> list[str]:
    """The deprecated ``{NAME}`` placeholders the template uses: grid names and ``seed``."""
    known = {*names, "seed"}
    return [n for n in placeholders(template_text) if n in known]


def plan(
    template_text: str, grid: dict[str, Sequence], seeds: Sequence[int], name: str = "<template>"
) -> list[Run]:
    """Every run of the sweep, in grid order (the first grid name varies slowest, seeds
    fastest); duplicates are dropped. Checks first, before anything runs: the template
    parses, every grid name reaches it (a setting always does; a variable must be read by
    the script, a deprecated ``{NAME}`` placeholder counts), the script does not assign or
    set a grid name itself (it would override the grid), several seeds are read as ``seed``
    (or ``{seed}``), variables' values are numbers. ``name`` is the template's, for messages."""
    if not isinstance(grid, dict):
        raise FrothError("the grid is a dict {name: [values]}")
    names = [str(n) for n in grid]
    for n in names:
        if not IDENTIFIER.match(n):
            raise FrothError(f"grid name '{n}' is not an identifier")
        if n == "seed":
            raise FrothError("'seed' is not a grid name: give seeds with --seeds (seeds=)")
    seeds = [_as_seed(s) for s in seeds]
    if not seeds:
        raise FrothError("no seeds: give at least one (e.g. --seeds 1)")
    legacy = legacy_placeholders(template_text, names)
    procedures = set(re.findall(r"(?i)\bprocedure\s+([A-Za-z_]\w*)", template_text))
    unknown = [
        n
        for n in placeholders(template_text)
        if n not in legacy and canonical(n) is None and n not in procedures
    ]
    if unknown:  # `{Ehat}` is neither a grid name nor a block of a command: a typo
        raise FrothError(
            "template placeholder"
            + ("s " if len(unknown) > 1 else " ")
            + ", ".join(f"{{{n}}}" for n in unknown)
            + " ha"
            + ("ve" if len(unknown) > 1 else "s")
            + " no --grid values",
            hint=(f"the grid has {', '.join(names)}; " if names else "")
            + "give each with --grid NAME=v1,v2 (and write the name, not {NAME}: grid values "
            "are the script's settings and variables)",
        )
    columns: list[list[tuple[str, object]]] = []
    for n in names:
        vals = list(grid[n]) if not isinstance(grid[n], (str, bytes)) else [grid[n]]
        if not vals:
            raise FrothError(f"grid name {n} has no values")
        texts = []
        for v in vals:
            t = value_text(v)
            if not t or "\n" in t or "\r" in t:
                raise FrothError(f"grid value {v!r} of {n} is empty or has a line break")
            texts.append((t, v))
        columns.append(list(dict((t, (t, v)) for t, v in texts).values()))
    first = {n: col[0][0] for n, col in zip(names, columns, strict=True)}
    uses = _uses(fill(template_text, {**first, "seed": str(seeds[0])}), name)
    preset: list[str] = []  # grid names given to the Session before the script runs
    for n in names:
        if _kind(n) == "set":
            if n.lower() in uses.sets:
                if n in legacy:  # `set E_hat {E_hat}`: the filled line sets it, as before
                    continue
                raise FrothError(
                    f"the template sets {n} itself (`set {n} ...`), which would override "
                    f"--grid {n}: a grid setting is set before the script runs",
                    hint=f"delete that `set {n}` line from the template",
                )
            preset.append(n)
            continue
        Session(out=io.StringIO()).interpreter.check_variable_name(n)  # not `energy`, ...
        if n in uses.assigns:
            if n in legacy:
                continue
            raise FrothError(
                f"the template assigns {n} itself, which would override --grid {n}: a grid "
                "variable is defined before the script runs",
                hint=f"delete the assignment to {n} from the template",
            )
        if n not in uses.reads and n not in legacy and not uses.opens:
            raise FrothError(
                f"grid name {n} is not in the template: it is not a setting, and the script "
                f"never reads a variable {n}",
                hint="a grid name is a setting (set before the script runs) or a variable "
                "the script uses, e.g. `shear 1 rate rate`",
            )
        preset.append(n)
    if len(seeds) > 1 and "seed" not in legacy and "seed" not in uses.reads and not uses.opens:
        raise FrothError(
            f"{len(seeds)} seeds but the template never reads the variable seed: every seed "
            "would run the same script",
            hint="use seed in the template (e.g. `voronoi 64 seed seed`) or give one seed",
        )
    if len(seeds) > 1 and "seed" in uses.assigns and "seed" not in legacy:
        raise FrothError("the template assigns seed itself, which would override --seeds")
    variables: dict[tuple[str, str], float] = {}
    for n, col in zip(names, columns, strict=True):
        if n not in preset or _kind(n) != "var":
            continue
        for t, _ in col:
            try:
                variables[(n, t)] = variable_value(n, t, "--grid")
            except FrothError as err:
                if n not in legacy:  # a word filled into a {NAME} needs no variable
                    raise FrothError(
                        f"--grid {n}={t}: not a number ({err.message.splitlines()[0]})",
                        hint=f"{n} is not a setting, so it is a script variable, and a "
                        "variable is a number (settings take words: --grid integrator=rkc,explicit)",
                    ) from None
    runs: list[Run] = []
    seen: set[str] = set()
    for combo in itertools.product(*columns, dict.fromkeys(seeds)):
        *points, seed = combo
        settings = {n: t for n, (t, _) in zip(names, points, strict=True)}
        values = {n: v for n, (_, v) in zip(names, points, strict=True)}
        key = run_key(template_text, settings, seed)
        if key in seen:
            continue
        seen.add(key)
        script = fill(
            template_text,
            {
                **{n: settings[n] for n in legacy if n in settings},
                **({"seed": str(seed)} if "seed" in legacy else {}),
            },
        )
        inputs: list[tuple[str, str, object]] = [
            ("set", n, settings[n])
            if _kind(n) == "set"
            else ("var", n, variables[(n, settings[n])])
            for n in preset
            if _kind(n) == "set" or (n, settings[n]) in variables
        ]
        if "seed" not in uses.assigns:
            inputs.append(("var", "seed", float(seed)))
        runs.append(Run(len(runs), settings, values, seed, key, script, tuple(inputs)))
    return runs


def _as_seed(s: object) -> int:
    try:
        seed = int(s)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise FrothError(f"a seed is an integer, not {s!r}") from None
    if seed != s and not isinstance(s, str):
        raise FrothError(f"a seed is an integer, not {s!r}")
    return seed


def parse_grid(items: list[str]) -> dict[str, list[str]]:
    grid: dict[str, list[str]] = {}
    for item in items:
        name, eq, values = item.partition("=")
        name = name.strip()
        if not eq or not name:
            raise FrothError(f"--grid takes NAME=v1,v2,..., not '{item}'")
        if name in grid:
            raise FrothError(f"--grid {name} given twice")
        vals = [v.strip() for v in values.split(",")]
        if not values.strip() or any(not v for v in vals):
            raise FrothError(f"--grid {name}: empty value in '{values}'")
        grid[name] = vals
    return grid


def parse_seeds(text: str) -> list[int]:
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)\s*-\s*(\d+)", part)
        if m:
            a, b = int(m.group(1)), int(m.group(2))
            if b < a:
                raise FrothError(f"--seeds: empty range '{part}'")
            seeds.extend(range(a, b + 1))
        elif re.fullmatch(r"[+-]?\d+", part):
            seeds.append(int(part))
        else:
            raise FrothError(f"--seeds takes integers and ranges A-B, not '{part}'")
    return seeds
