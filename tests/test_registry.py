"""One command = one grammar rule + one registered function + one help page (docs/STYLE.md, 3)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from froth.interp import commands
from froth.interp.commands import COMMANDS, SECTIONS, help_text, sections
from froth.interp.interpreter import parse, parser

REPO = Path(__file__).resolve().parent.parent
GRAMMAR = REPO / "grammar" / "commands.lark"
DOCS = REPO / "docs" / "commands"


def grammar_commands() -> set[str]:
    """The alternatives of the `command` rule in grammar/commands.lark."""
    text = GRAMMAR.read_text()
    m = re.search(r"^\?command:(.*?)(?=^\S|\Z)", text, flags=re.S | re.M)
    assert m, "grammar/commands.lark has no `?command:` rule"
    names = {alt.strip() for alt in m.group(1).split("|")}
    names.discard("")
    return names


def test_commands_grammar_and_help_pages_agree():
    registered = set(COMMANDS)
    rules = grammar_commands()
    pages = {p.stem for p in DOCS.glob("*.md")}
    problems = []
    for label, got in (("grammar rules", rules), ("help pages", pages)):
        if got - registered:
            problems.append(f"{label} without a registered command: {sorted(got - registered)}")
        if registered - got:
            problems.append(f"registered commands without {label}: {sorted(registered - got)}")
    assert not problems, "\n".join(problems)


def test_every_command_rule_is_defined_in_the_parser():
    defined = {str(r.origin.name) for r in parser().rules}
    assert grammar_commands() <= defined


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_help_page_file_matches_the_docstring(name):
    page = DOCS / f"{name}.md"
    assert page.read_text(encoding="utf-8") == help_text(name), (
        f"docs/commands/{name}.md is stale; regenerate with "
        "`python -c \"import froth.interp.commands as c; c.write_docs('docs/commands')\"`"
    )


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_help_page_has_every_section_in_order(name):
    text = help_text(name)
    found = re.findall(r"^## (\w+)$", text, flags=re.M)
    assert found == list(SECTIONS), f"{name}: sections {found}"
    assert all(sections(name)[s] for s in SECTIONS), f"{name} has an empty section"


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_syntax_form_and_example_mentions_and_parses(name):
    syn = commands.usage(name)
    assert syn, f"{name}: no syntax lines"
    for form in syn:
        first = form.split()[0].lower()
        assert commands.canonical(first) == name or first == "for" or name == "procedure", form
    examples = sections(name)["Examples"]
    code = "\n".join(ln[4:] for ln in examples.splitlines() if ln.startswith("    "))
    parse(code)  # every example is valid syntax (raises FrothError otherwise)


def test_the_docs_are_in_the_package_not_only_the_checkout():
    # help comes from docstrings, so an installed wheel has it without docs/
    for name in COMMANDS:
        assert COMMANDS[name].func.__doc__
    assert "E_hat" in help_text("set")  # the settings table is generated into `help set`
