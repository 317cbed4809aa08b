"""`froth check`'s view of procedure depth: the chains of calls it can follow in the text.

``CallChains(tree)`` finds, for each procedure a file defines once, how many calls one call
to it nests at once when it recurses nowhere; ``check(call, source)`` refuses a call outside
any procedure whose chain passes MAX_CALL_DEPTH, at the call and with the message `froth
run` gives there, and returns a note for a call into a recursion (its depth is known only
when it runs). Iterative throughout: a chain may be thousands of procedures long.
"""

from __future__ import annotations

from lark import Tree

from froth.errors import FrothError
from froth.interp.interpreter import MAX_CALL_DEPTH, Source, node_loc
from froth.lang.args import arguments


class CallChains:
    """The procedure calls of one file that do not recurse, followed as `froth run` would
    nest them: a call outside any procedure whose chain of calls (through the procedures
    this file defines once, in any branch, as the literal values are checked) goes deeper
    than MAX_CALL_DEPTH is refused at the call run time would refuse, with its message. A
    procedure that calls itself, directly or through others, nests as deep as its values
    say when it runs: check leaves it (and every chain through it, or through a procedure
    defined twice or elsewhere) to run time."""

    def __init__(self, tree: Tree) -> None:
        bodies: dict[str, list[Tree]] = {}
        self.inside: set[int] = set()  # the call nodes within a procedure's body
        for node in tree.iter_subtrees():
            if node.data == "procedure":
                bodies.setdefault(str(arguments(node).name), []).append(node)
        self.calls: dict[str, list[Tree]] = {}
        self.recurses: set[str] = set()  # procedures that call themselves, or reach one that does
        for name, nodes in bodies.items():
            found = _calls_in(nodes[-1])
            self.inside.update(id(c) for n in nodes for c in _calls_in(n))
            if len(nodes) == 1:
                self.calls[name] = found
        self.depth = self._depths()

    def _depths(self) -> dict[str, int | None]:
        """For each procedure: the most calls nested at once by one call to it (1: it calls
        none), or None when that is known only at run time. Iterative: a chain may be long."""
        depth: dict[str, int | None] = {}
        active: set[str] = set()
        for root in self.calls:
            stack = [(root, iter(self.calls[root]))]
            active.add(root)
            best: dict[str, int | None] = {root: 1}
            while stack:
                name, it = stack[-1]
                call = next(it, None)
                if call is None:
                    stack.pop()
                    active.discard(name)
                    depth[name] = best[name]
                    if stack:
                        parent = stack[-1][0]
                        d = depth[name]
                        if d is None or best[parent] is None:
                            best[parent] = None
                        else:
                            best[parent] = max(best[parent], d + 1)
                    continue
                callee = str(call.children[0])
                if callee in active or callee not in self.calls:
                    best[name] = None  # recursion, or a procedure not followed here
                    if callee in active:
                        self.recurses.update(n for n, _ in stack)
                    continue
                if callee in depth:
                    d = depth[callee]
                    if callee in self.recurses:
                        self.recurses.update(n for n, _ in stack)
                    b = best[name]
                    best[name] = None if d is None or b is None else max(b, d + 1)
                    continue
                active.add(callee)
                best[callee] = 1
                stack.append((callee, iter(self.calls[callee])))
        return depth

    def check(self, node: Tree, source: Source) -> str | None:
        """Refuse a call outside the procedures whose chain is too deep; a note (returned)
        for one whose depth only a run can tell."""
        if id(node) in self.inside:
            return None
        name = str(node.children[0])
        d = self.depth.get(name)
        if d is None and name in self.recurses:
            return (
                f"note: {source.name}:{node_loc(node, source).line}: {name} calls itself "
                "(directly or through other procedures): how deep it nests depends on values "
                f"known when it runs; a run refuses the call nested {MAX_CALL_DEPTH + 1} deep"
            )
        if d is None or d <= MAX_CALL_DEPTH:
            return None
        call, level = node, 1  # follow the deepest chain to the call that passes the limit
        while level <= MAX_CALL_DEPTH:
            name = str(call.children[0])
            call = max(
                (c for c in self.calls[name] if self.depth.get(str(c.children[0])) is not None),
                key=lambda c: self.depth[str(c.children[0])],
            )
            level += 1
        raise FrothError(
            f"procedure calls nested more than {MAX_CALL_DEPTH} deep",
            node_loc(call.children[0], source),
        )


def _calls_in(procedure: Tree) -> list[Tree]:
    """The call nodes of a procedure's body, not those of a procedure defined inside it."""
    found, stack = [], [arguments(procedure).body.node]
    while stack:
        node = stack.pop()
        if node.data == "call":
            found.append(node)
        for child in node.children:
            if isinstance(child, Tree) and child.data != "procedure":
                stack.append(child)
    return found
