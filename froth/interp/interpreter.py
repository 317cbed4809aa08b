"""Run parsed command text (grammar/commands.lark) against a Session.

One grammar rule per command; ``Interpreter.visit`` finds the command's registered function
by the rule's name (``froth.interp.commands.COMMANDS``), so adding a command is one rule, one
decorated function and one help page. Control flow (blocks, repeat, for, if, procedures,
includes) and the checks before a run are here; the text before it runs (the parser, sources,
parse errors, input limits) is froth.interp.parsing, and the values a script reads (names,
results, attributes, aggregates) froth.interp.values. Errors carry file:line:col and a caret.
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass

from lark import Token, Tree
from lark.exceptions import UnexpectedInput

from froth import fileio
from froth.errors import FrothError, FrothInterrupted, SourceLoc
from froth.interp.commands import COMMANDS, canonical, command_names
from froth.interp.context import (
    MAX_READ_CHARS,  # noqa: F401 - froth.interp.interpreter.MAX_READ_CHARS, as before
    BreakLoop,
    ContinueLoop,
    QuitScript,
    read_text,
    suggest,
)
from froth.interp.elements import ElementTable
from froth.interp.parsing import (  # noqa: F401 - imported from here by the CLI, the REPL, tests
    MAX_BLOCK_DEPTH,
    MAX_CALL_DEPTH,
    MAX_INCLUDE_CHARS,
    MAX_INCLUDE_DEPTH,
    MAX_LINE_CHARS,
    MAX_SCRIPT_TOKENS,
    PYTHON_DEPTH,
    Source,
    check_line_lengths,
    check_script_size,
    is_incomplete,
    node_loc,
    parse,
    parse_raw,
    parser,
    python_depth,
    unknown_command,
    variable_value,
)
from froth.interp.se_lang import SEStatements
from froth.interp.values import Values
from froth.lang.args import ArgumentError, arguments
from froth.settings import REGISTRY

# ------------------------------------------------------------------ statements
LOOP_RULES = frozenset(("repeat", "for", "for_range", "while", "foreach"))
# the statements with a `{ }` (define_command: Surface Evolver's `NAME := { ... }`)
_HOLDS_BLOCKS = LOOP_RULES | {"block", "if", "procedure", "define_command"}
_DEFINES = ("procedure", "define_command")  # the statements that define a procedure
_OUTPUTS = frozenset(("dump", "record", "plot", "movie", "checkpoint"))  # a file named by path
_RELAXES = ("hessian", "hessian_seek")  # commands that run `relax until` (a checkpoint's)


# ------------------------------------------------------------------ the interpreter
@dataclass
class Procedure:
    name: str
    params: list[str]
    body: Tree
    source: Source


class Interpreter(SEStatements, Values):
    """Runs parsed command trees. ``visit(tree)`` dispatches by rule name: registered
    commands go to their function in ``froth.interp.commands``, the rest to methods here."""

    def __init__(self, session) -> None:
        self.session = session
        self.globals: dict[str, float] = {}
        self.frames: list[dict[str, float]] = []
        self.procedures: dict[str, Procedure] = {}
        self.sources: list[Source] = []
        self.include_depth = 0
        self.bound: dict[str, tuple[str, int]] = {}  # foreach names -> (kind, index)
        self.current: list[tuple[str, int]] = []  # the element an aggregate is looking at
        self._table: ElementTable | None = None
        self._eval_depth = 0
        self._table_held = False  # inside Values.one_table: one ElementTable for all
        # where the script is, for a checkpoint: one frame per block ({"k": "block", "i":
        # the statement running}) and per loop, if or procedure call (froth.interp.checkpoint)
        self.position: list[dict] = []
        self.resume: list[dict] = []  # frames of a checkpoint still to walk back into
        self.resume_protocol: dict | None = None  # a relax/shear/oscillate to finish
        self.opaque = 0  # > 0 inside a construct a checkpoint cannot return into (foreach)
        # the commands running (innermost last), for the outputs they claim: (name, tree,
        # source); command_loc() makes the SourceLoc when it is asked for
        self.commands: list[tuple[str, Tree, Source]] = []

    # ------------------------------------------------------------ entry points
    @property
    def source(self) -> Source:
        return self.sources[-1] if self.sources else Source("<script>", "")

    def run_text(
        self, text: str, name: str = "<script>", directory: str | None = None, first_line: int = 1
    ) -> None:
        """Parse, check and run ``text``; ``first_line``: the line of the input it starts on
        (the REPL numbers the lines of a session, piped or typed, from 1 on)."""
        source = Source(name, text, directory=directory, first_line=first_line)
        with self.session.at_once():  # parsing a huge script: one Ctrl-C stops it
            tree = parse(text, source, first_line)
            self.check_tree(tree, source)
        self.run_tree(tree, source)

    def check_text(self, text: str, name: str = "<script>", directory: str | None = None) -> Tree:
        source = Source(name, text, directory=directory)
        tree = parse(text, source)
        self.check_tree(tree, source)
        return tree

    def run_tree(self, tree: Tree, source: Source) -> None:
        self.sources.append(source)
        try:
            with python_depth():
                self.visit(tree)
        except QuitScript:
            if len(self.sources) > 1:
                raise
            self.session.quit_requested = True
        except RecursionError:  # pragma: no cover - the limits above keep below it
            raise FrothError("the script is nested too deeply", node_loc(tree, source)) from None
        finally:
            self.sources.pop()

    def run_file(self, path: str) -> None:
        """Run a script, or load a datafile and run its commands after `read` (the same as
        ``Session.open(path, commands="run")``, which is the one way in)."""
        self.session.open(path, commands="run")

    def datafile_commands(self, path: str, text: str, loaded, run: bool = True, note=None):
        """Check, and with ``run`` run, the commands after a datafile's `read` (``loaded``:
        its froth.lang.datafile.LoadResult, ``text`` the file's text); without ``run``,
        return their tree (None if there are none). A Surface Evolver
        file's kept statements run one by one: one froth cannot run (a name only SE knows)
        is passed to ``note`` and skipped, as the lines froth did not keep are."""
        commands = (getattr(loaded, "commands", "") or "").strip()
        if not commands:
            return None  # (a Surface Evolver file's other commands are listed by the loader)
        first = int(getattr(loaded, "commands_line", 1) or 1)
        source = Source.of_file(path, text)
        tree = parse(loaded.commands, source, first_line=first)
        self.check_tree(tree, source)
        if not run:
            return tree
        if getattr(loaded, "format", "froth") != "fe":
            self.run_tree(tree, source)
            return None
        # one tree per statement, so a checkpoint could not find its place again
        self.opaque += 1
        try:
            for stmt in tree.children:
                try:
                    self.run_tree(Tree("start", [stmt]), source)
                except FrothInterrupted:
                    raise
                except FrothError as err:
                    where = f"{path}:{err.loc.line}" if err.loc and err.loc.line else path
                    if note is not None:
                        note(f"note: {where}: {err.message} (Surface Evolver command, not run)")
        finally:
            self.opaque -= 1

    def script_id(self, path: str, text: str) -> None:
        """The top-level script a checkpoint belongs to: (path, sha256 of its text) as
        ``session.script`` (froth.interp.checkpoint); an included file does not count."""
        if not self.sources:
            self.session.script = (path, hashlib.sha256(text.encode("utf-8")).hexdigest())

    # ------------------------------------------------------------ static checks
    def check_tree(self, tree: Tree, source: Source) -> None:
        """Errors that need no running: unknown settings, unknown commands/procedures."""
        defined = set(self.procedures)
        self._collect_procedures(tree, source, defined, depth=0)
        self._check(tree, source, defined)

    def _collect_procedures(self, tree: Tree, source: Source, out: set[str], depth: int) -> None:
        """Procedure names defined in ``tree`` and in the scripts it includes or loads."""
        for node in tree.iter_subtrees():
            if node.data == "procedure":
                out.add(str(arguments(node).name))
            elif node.data == "define_command":
                out.add(str(node.children[0]))
            elif node.data in ("include", "load") and depth < MAX_INCLUDE_DEPTH:
                path = self._resolve(self.string(arguments(node).path), source)
                try:  # bounded as `include` is: a huge or endless file is refused when run
                    text = read_text(path, limit=MAX_INCLUDE_CHARS, regular=True)
                    sub = Source.of_file(path, text)
                    check_line_lengths(text, sub)
                    check_script_size(text, sub)
                    subtree = parse_raw(text)
                except FrothInterrupted:
                    raise  # (a FrothError too: one Ctrl-C stops the check at once)
                except (FrothError, UnexpectedInput):
                    continue  # reported when it runs
                self._collect_procedures(subtree, sub, out, depth + 1)

    def _check_loops(self, tree: Tree, source: Source) -> None:
        """`break` and `continue` only inside a loop (a procedure body starts afresh)."""
        stack = [(tree, False)]
        while stack:
            node, in_loop = stack.pop()
            for child in node.children:
                if not isinstance(child, Tree):
                    continue
                if child.data in ("break", "continue") and not in_loop:
                    raise FrothError(
                        f"`{child.data}` outside a loop",
                        node_loc(child, source),
                        hint="it leaves (break) or restarts (continue) the innermost repeat, "
                        "for, while or foreach",
                    )
                if child.data in LOOP_RULES:
                    stack.append((child, True))
                elif child.data in _DEFINES:
                    stack.append((child, False))
                elif child.data in ("block", "if"):
                    stack.append((child, in_loop))

    def _check_nesting(self, tree: Tree, source: Source) -> None:
        """Blocks nested at most MAX_BLOCK_DEPTH deep (an `else if` is a block in the
        `else`; a procedure's body counts from its own braces): the interpreter recurses
        through them, and this bounds the Python frames of one procedure call."""
        stack = [(tree, 0)]
        while stack:
            node, depth = stack.pop()
            for k, child in enumerate(node.children):
                if not isinstance(child, Tree) or child.data not in _HOLDS_BLOCKS:
                    continue  # (an expression holds no block: not walked)
                inner = 0 if child.data in _DEFINES else depth  # a body starts afresh
                if child.data == "block" or (node.data == "if" and k == 2 and child.data == "if"):
                    inner += 1
                    if inner > MAX_BLOCK_DEPTH:
                        raise FrothError(
                            f"blocks nested more than {MAX_BLOCK_DEPTH} deep (an `else if` "
                            "counts as a block inside the `else`)",
                            node_loc(child, source),
                            hint="a procedure can hold the inner blocks: its body starts "
                            "at depth 1 again",
                        )
                stack.append((child, inner))

    def _check(self, tree: Tree, source: Source, defined: set[str]) -> None:
        self._check_loops(tree, source)
        self._check_nesting(tree, source)
        for node in tree.iter_subtrees():
            if node.data == "set" and (name_tok := arguments(node).name) is not None:
                if str(name_tok).lower() not in REGISTRY:
                    hint = suggest(str(name_tok), [s.name for s in REGISTRY.values()])
                    raise FrothError(
                        f"unknown setting '{name_tok}'",
                        node_loc(name_tok, source),
                        hint=hint or "`help set` lists the settings",
                    )
            elif node.data in _OUTPUTS and (path := getattr(arguments(node), "path", None)):
                self._check_output_folder(path, source)
            elif node.data == "call":
                name = str(node.children[0])
                if name not in defined:
                    choices = sorted(defined) + sorted(COMMANDS)
                    kind = "unknown procedure" if len(node.children) > 1 else "unknown command"
                    message, hint = unknown_command(name, choices, kind)
                    raise FrothError(message, node_loc(node.children[0], source), hint=hint)

    def _check_output_folder(self, tok: Token, source: Source) -> None:
        """An output's folder must exist before the script runs: found missing only when
        the command is reached, it ended a long run with its work unsaved."""
        name = self.output_path(tok)
        if name:  # (an empty name is the command's own error, when it runs)
            try:
                fileio.check_folder(name)
            except FrothError as err:
                err.hint = err.hint or (
                    "make the folder first: froth checks every output's folder before a "
                    "script runs, so that a run does not end on it with its work unsaved"
                )
                raise err.with_loc(node_loc(tok, source)) from None

    # ------------------------------------------------------------ dispatch
    def visit(self, tree: Tree):
        cmd = COMMANDS.get(tree.data)
        if cmd is not None:
            return self.run_command(cmd, tree)
        method = getattr(self, "rule_" + str(tree.data), None)
        if method is None:  # pragma: no cover - a grammar rule without a handler
            raise FrothError(f"internal: no handler for rule '{tree.data}'")
        return method(tree)

    def command_loc(self) -> tuple[str, SourceLoc] | None:
        """The command running now (the innermost): its name and where it is; None
        outside a script (the Python API calling the Session)."""
        if not self.commands:
            return None
        name, tree, source = self.commands[-1]
        return name, node_loc(tree, source)

    def run_command(self, cmd, tree: Tree):
        self.check_interrupt()
        self.commands.append((cmd.name, tree, self.source))
        try:
            if self.resume_protocol is not None and not self.resume:
                result = self._finish_protocol(cmd, tree)
            else:
                result = cmd.func(self, arguments(tree))  # typed (froth.lang.args), or the tree
        except ArgumentError as err:
            raise err.with_loc(node_loc(err.node, self.source)) from None
        except FrothError as err:
            raise err.with_loc(node_loc(tree, self.source)) from None
        except (ArithmeticError, ValueError) as err:
            raise FrothError(f"{cmd.name}: {err}", node_loc(tree, self.source)) from None
        finally:
            self.commands.pop()
        if isinstance(result, dict):
            result = {"command": cmd.name, **{k: v for k, v in result.items() if k != "command"}}
            self.session.emit(result)
        self.session.redraw()  # the live view (`show`), when one is open and a redraw is due
        return result

    def check_interrupt(self) -> None:
        if self.session.interrupt.is_set():
            self.session.interrupt.clear()
            raise FrothInterrupted("interrupted")

    def statements(self, children) -> None:
        start = 0
        back = self.resume_frame("block")
        if back is not None:  # resuming: the statements before are done (their effects are
            start = int(back["i"])  # in the checkpoint); procedures are defined again
            pending, self.resume_protocol = self.resume_protocol, None
            try:
                for stmt in children[:start]:
                    if isinstance(stmt, Tree) and stmt.data in _DEFINES:
                        self.visit(stmt)
            finally:
                self.resume_protocol = pending
        frame = {"k": "block", "i": start}
        self.position.append(frame)
        try:
            for i in range(start, len(children)):
                stmt = children[i]
                if stmt is None:
                    continue
                frame["i"] = i
                try:  # a signal between statements: located at the one it kept from running
                    self.check_interrupt()
                    self.session.checkpoint_boundary()  # (its errors: at `checkpoint`)
                    self.visit(stmt)
                except FrothError as err:
                    raise err.with_loc(node_loc(stmt, self.source)) from None
        finally:
            self.position.pop()

    # ------------------------------------------------------------ checkpoint and resume
    def resume_frame(self, kind: str) -> dict | None:
        """The next frame of a checkpoint being resumed into, if any (it must be a ``kind``)."""
        if not self.resume:
            return None
        frame = self.resume.pop(0)
        if frame.get("k") != kind:
            raise FrothError(
                f"cannot resume: the checkpoint was inside a {frame.get('k')} where this "
                f"script has a {kind}"
            )
        return frame

    def resumable(self) -> bool:
        """Whether a checkpoint taken now could be resumed into (not inside a foreach, not
        while a resume is still walking back in)."""
        return self.opaque == 0 and not self.resume and self.resume_protocol is None

    def _finish_protocol(self, cmd, tree: Tree):
        state, self.resume_protocol = self.resume_protocol, None
        kind = state["call"]["command"]
        # Surface Evolver's hessian and hessian_seek run `relax until` (se_commands)
        same = COMMANDS[kind] is cmd or (kind == "relax" and cmd.name in _RELAXES)
        if cmd.name not in ("relax", "shear", "oscillate", *_RELAXES) or not same:
            raise FrothError(
                f"cannot resume: the checkpoint was taken in a {kind}, and this statement is "
                f"a {cmd.name}",
                node_loc(tree, self.source),
            )
        return self.session.resume_protocol(state)

    def rule_start(self, tree: Tree) -> None:
        self.statements(tree.children)

    def rule_block(self, tree: Tree) -> None:
        self.statements(tree.children)

    # ------------------------------------------------------------ loops
    def loop(self, kind: str, setup, passes, block: Tree, begin=None) -> None:
        """Run ``block`` once per pass of a loop, with a position frame for checkpoints.

        ``setup()`` evaluates the loop's bounds once (a dict, kept in the frame so that a
        resumed run does not evaluate them again); ``passes(frame)`` yields the pass numbers
        and does each pass's own work (a loop variable, a condition) before it is yielded.
        Resuming, the interrupted pass is entered without that work (``begin``: its number)."""
        back = self.resume_frame(kind)
        if back is not None:
            frame = back
            frame["resumed"] = True
        else:
            frame = {"k": kind, "pass": 0, **setup()}
        self.position.append(frame)
        try:
            for p in passes(frame):
                frame["pass"] = p
                frame.pop("resumed", None)
                if not self.loop_pass(block):
                    break
        finally:
            self.position.pop()

    def loop_pass(self, block: Tree) -> bool:
        """One pass of a loop's body; False when it ran `break`."""
        self.check_interrupt()
        try:
            self.visit(block)
        except BreakLoop:
            return False
        except ContinueLoop:
            pass
        return True

    def rule_for_range(self, tree: Tree) -> None:
        r = arguments(tree)  # froth.lang.args.ForRange
        var = str(r.var)

        def setup() -> dict:
            a = self.integer(r.start, "the start of the range")
            b = self.integer(r.stop, "the end of the range")
            if b - a > 10**9:
                raise FrothError("the for loop would run more than 1e9 times", self.loc(r.meta))
            self.check_variable_name(var, self.loc(r.var))
            return {"a": a, "b": b}

        def passes(frame):
            for k in range(frame["pass"], frame["b"] - frame["a"] + 1):
                if not frame.get("resumed"):
                    self.assign_name(var, float(frame["a"] + k))
                yield k

        self.loop("for", setup, passes, r.body.node)

    def rule_set_element(self, tree: Tree) -> None:
        """`set bubble[i].target_area V`, and Surface Evolver's `set body[i] target V`,
        `set edge[i] tension T` (froth.interp.se_lang)."""
        s = arguments(tree)  # froth.lang.args.SetElement
        kind, index = self.element(s.element)
        attr = self.settable(kind, index, str(s.attr), s.attr)
        self.set_attribute(kind, index, attr, self.number(s.value), s.value, s.meta)

    def integer(self, node, what: str, minimum: int | None = None) -> int:
        v = self.number(node)
        if not math.isfinite(v) or v != int(v):
            raise FrothError(
                f"{what} must be a whole number, not {v:g}", node_loc(node, self.source)
            )
        n = int(v)
        if minimum is not None and n < minimum:
            raise FrothError(
                f"{what} must be at least {minimum}, not {n}", node_loc(node, self.source)
            )
        return n

    def positive(self, node, what: str) -> float:
        v = self.number(node)
        if not v > 0:
            raise FrothError(f"{what} must be positive, not {v:g}", node_loc(node, self.source))
        return v

    def string(self, tok: Token) -> str:
        return str(tok)[1:-1]

    def input_path(self, tok: Token) -> str:
        """A file to read: as given if it exists, else next to the running script."""
        return self._resolve(self.string(tok), self.source)

    @staticmethod
    def _resolve(name: str, source: Source) -> str:
        name = os.path.expanduser(name)
        if os.path.isabs(name) or os.path.exists(name):
            return name
        d = source.directory
        if d and os.path.exists(os.path.join(d, name)):
            return os.path.join(d, name)
        return name

    def output_path(self, tok: Token) -> str:
        return os.path.expanduser(self.string(tok))

    def loc(self, node) -> SourceLoc:
        return node_loc(node, self.source)

    # ------------------------------------------------------------ control flow

    def include(self, path: str, tok: Token) -> None:
        if self.include_depth >= MAX_INCLUDE_DEPTH:
            raise FrothError(
                f"include nested more than {MAX_INCLUDE_DEPTH} deep (does a file include itself?)",
                self.loc(tok),
            )
        with self.session.at_once():
            text = read_text(path, self.loc(tok), limit=MAX_INCLUDE_CHARS, regular=True)
        self.session.protect(path)  # an included file is an input: never an output
        source = Source.of_file(path, text)
        with self.session.at_once():
            tree = parse(text, source)
            self.check_tree(tree, source)
        self.include_depth += 1
        try:
            self.run_tree(tree, source)
        finally:
            self.include_depth -= 1

    def define(self, name: str, params: list[str], body: Tree, tok: Token) -> None:
        if canonical(name) is not None:  # a command or an alias (SE's q, r: quit, refine)
            raise FrothError(f"'{name}' is a command; choose another procedure name", self.loc(tok))
        if len(set(params)) != len(params):
            raise FrothError(f"procedure {name} repeats a parameter name", self.loc(tok))
        for p in params:
            self.check_variable_name(p, self.loc(tok))
        self.procedures[name] = Procedure(name, params, body, self.source)

    def rule_call(self, tree: Tree) -> None:
        name_tok = tree.children[0]
        name = str(name_tok)
        args = [a for a in tree.children[1:] if a is not None]
        proc = self.procedures.get(name)
        if proc is None:
            message, hint = unknown_command(
                name, list(self.procedures) + command_names(), "unknown command or procedure"
            )
            raise FrothError(message, self.loc(name_tok), hint=hint)
        if len(args) != len(proc.params):
            raise FrothError(
                f"procedure {name} takes {len(proc.params)} argument(s), not {len(args)}",
                self.loc(name_tok),
            )
        resuming = bool(self.resume)  # the arguments were evaluated before the checkpoint
        values = [0.0] * len(args) if resuming else [self.number(a) for a in args]
        if len(self.frames) >= MAX_CALL_DEPTH:
            raise FrothError(
                f"procedure calls nested more than {MAX_CALL_DEPTH} deep", self.loc(name_tok)
            )
        local = dict(zip(proc.params, values, strict=True))
        back = self.resume_frame("call")
        if back is not None:
            local = dict(back["locals"])
        self.frames.append(local)
        self.sources.append(proc.source)
        self.position.append({"k": "call", "name": name, "locals": local})
        try:
            self.visit(proc.body)
        finally:
            self.position.pop()
            self.sources.pop()
            self.frames.pop()
