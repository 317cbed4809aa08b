"""The runs of a sweep: the template, the grid x seeds, each run's key; the --grid/--seeds specs."""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from froth.errors import FrothError

PLACEHOLDER = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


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
    """The placeholder names of a template, in order of first appearance."""
    return list(dict.fromkeys(m.group(1) for m in PLACEHOLDER.finditer(text)))


def fill(text: str, values: dict[str, str]) -> str:
    """The template with every ``{NAME}`` replaced by ``values[NAME]`` (all must be given)."""

    def repl(m: re.Match) -> str:
        name = m.group(1)
        if name not in values:
            raise FrothError(f"template placeholder {{{name}}} has no value")
        return values[name]

    return PLACEHOLDER.sub(repl, text)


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
    """One point of the grid: settings (name -> text) in grid order, seed, key, script."""

    index: int
    settings: dict[str, str]
    values: dict[str, object]  # the grid values as given (for the returned rows)
    seed: int
    key: str
    script: str


def plan(template_text: str, grid: dict[str, Sequence], seeds: Sequence[int]) -> list[Run]:
    """Every run of the sweep, in grid order (the first grid name varies slowest, seeds
    fastest). Checks that placeholders and grid names match; duplicates are dropped."""
    if not isinstance(grid, dict):
        raise FrothError("the grid is a dict {name: [values]}")
    names = [str(n) for n in grid]
    for name in names:
        if not IDENTIFIER.match(name):
            raise FrothError(f"grid name '{name}' is not an identifier")
        if name == "seed":
            raise FrothError("'seed' is not a grid name: give seeds with --seeds (seeds=)")
    seeds = [_as_seed(s) for s in seeds]
    if not seeds:
        raise FrothError("no seeds: give at least one (e.g. --seeds 1)")
    used = placeholders(template_text)
    unknown = [n for n in used if n not in names and n != "seed"]
    if unknown:
        raise FrothError(
            "template placeholder"
            + ("s " if len(unknown) > 1 else " ")
            + ", ".join(f"{{{n}}}" for n in unknown)
            + " ha"
            + ("ve" if len(unknown) > 1 else "s")
            + " no --grid values",
            hint=(f"the grid has {', '.join(names)}; " if names else "")
            + "give each with --grid NAME=v1,v2 (a literal block needs a space: `{ info }`)",
        )
    unused = [n for n in names if n not in used]
    if unused:
        raise FrothError(
            f"grid name{'s' if len(unused) > 1 else ''} {', '.join(unused)} "
            f"not in the template (no {{{unused[0]}}} placeholder)"
        )
    if "seed" not in used and len(seeds) > 1:
        raise FrothError(
            f"{len(seeds)} seeds but the template has no {{seed}} placeholder: "
            "every seed would run the same script",
            hint="use {seed} in the template (e.g. `voronoi 64 seed {seed}`) or give one seed",
        )
    columns: list[list[tuple[str, object]]] = []
    for name in names:
        vals = list(grid[name]) if not isinstance(grid[name], (str, bytes)) else [grid[name]]
        if not vals:
            raise FrothError(f"grid name {name} has no values")
        texts = []
        for v in vals:
            t = value_text(v)
            if not t or "\n" in t or "\r" in t:
                raise FrothError(f"grid value {v!r} of {name} is empty or has a line break")
            texts.append((t, v))
        columns.append(list(dict((t, (t, v)) for t, v in texts).values()))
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
        script = fill(template_text, {**settings, "seed": str(seed)})
        runs.append(Run(len(runs), settings, values, seed, key, script))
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
