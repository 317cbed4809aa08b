"""Input limits that hold (docs/limits.md): long comment lines, long scripts, procedure
depth wherever the call sits (run and check alike), --resume on devices and FIFOs, and the
line numbers of piped REPL input. The default tests assert outcomes (messages, lines,
exit codes); the time and memory budgets are asserted only in the slow test at the end
(and printed by bench/input_limits.py)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from conftest import froth_env, froth_exe, froth_run

from froth.errors import FrothError
from froth.interp.interpreter import (
    MAX_BLOCK_DEPTH,
    MAX_CALL_DEPTH,
    MAX_LINE_CHARS,
    MAX_SCRIPT_TOKENS,
    PYTHON_DEPTH,
)
from froth.interp.session import Session
from froth.lang import lines
from froth.lang.datafile import MAX_DATAFILE_LINE_CHARS


def error_of(path, mode="run") -> FrothError:
    with pytest.raises(FrothError) as info:
        Session().open(str(path), commands=mode)
    return info.value


# one froth process measured by a parent of its own: RUSAGE_CHILDREN keeps the largest child
# a process ever waited for, so pytest's own would carry earlier tests' peaks
_WRAP = (
    "import json, resource, subprocess, sys\n"
    "r = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
    "u = resource.getrusage(resource.RUSAGE_CHILDREN)\n"
    "print(json.dumps([r.returncode, u.ru_utime + u.ru_stime, u.ru_maxrss * 1024, r.stderr]))\n"
)


def measured(*args, cwd, timeout=300) -> tuple[int, float, int, str]:
    """(exit code, CPU seconds, peak resident bytes, stderr) of one `froth` run."""
    out = subprocess.run(
        [sys.executable, "-c", _WRAP, *froth_exe(), *args],
        cwd=cwd,
        env=froth_env(),
        capture_output=True,
        text=True,
        timeout=timeout,
        check=True,
    ).stdout
    code, cpu, peak, stderr = json.loads(out)
    return code, cpu, peak, stderr


# ------------------------------------------------------------------ long lines
def test_a_comment_line_over_the_limit_is_refused_with_its_line(tmp_path):
    # a // comment and a /* */ comment count as any text: exactly one character over the
    # limit is refused, at the limit passes (the boundary, not a tolerance)
    at = "// " + "a" * (MAX_LINE_CHARS - 3)
    (tmp_path / "ok.froth").write_text(f"x = 1\n{at}\nprint x\n")
    assert Session().open(str(tmp_path / "ok.froth"), commands="check").kind == "script"
    (tmp_path / "s.froth").write_text(f"x = 1\n{at}a\nprint x\n")
    for mode in ("run", "check"):
        err = error_of(tmp_path / "s.froth", mode)
        assert (err.loc.line, err.loc.column) == (2, 1)
        assert err.message == (
            "line 2 is longer than 10000 characters (the limit on one line of a script, "
            "with its continuations; comments count)"
        )
        assert err.loc.text == "// " + "a" * 57 + " ..."  # the caret line: the line's start
    (tmp_path / "b.froth").write_text("print 1\n/* " + "b" * MAX_LINE_CHARS + " */\n")
    assert error_of(tmp_path / "b.froth").loc.line == 2


@pytest.mark.integration
def test_a_huge_comment_line_is_refused_without_copies(tmp_path):
    # 50 MB in one comment line: `froth run` refuses it by the line check, exit 1, with a
    # peak under 400 MB: about 130 MB of imports, the text read once (decoding doubles it
    # for a moment), nothing per character. It was a MemoryError at 2.9 GB for 150 MB
    # (a list of the line's characters, 8 bytes each: 400 MB for these 50 MB alone).
    with open(tmp_path / "big.froth", "w") as f:
        f.write("// " + "c" * 50_000_000 + "\nx = 1\n")
    code, _, peak, stderr = measured("run", "big.froth", cwd=tmp_path)
    assert code == 1, stderr
    assert stderr.startswith("big.froth:1:1: line 1 is longer than 10000 characters")
    assert peak < 400e6, peak


def test_a_datafile_line_over_its_limit_is_refused(tmp_path):
    body = "torus\nperiods\n1 0\n0 1\n// " + "d" * MAX_DATAFILE_LINE_CHARS + "\nvertices\n"
    (tmp_path / "d.froth").write_text(body)
    err = error_of(tmp_path / "d.froth")
    assert err.loc.line == 5 and err.message == (
        "line 5 is longer than 1000000 characters (the limit on one line of a datafile; "
        "comments count)"
    )


def test_long_line_finds_the_first_line_over_the_limit():
    # exact line numbers: the helper both readers use
    assert lines.long_line("ab\ncde\nf", 2) == 2
    assert lines.long_line("ab\ncd\n", 2) is None
    assert lines.long_line("x" * 5, 4) == 1


# ------------------------------------------------------------------ long scripts
def test_a_script_over_the_token_limit_is_refused_before_parsing(tmp_path):
    # "x = 1" is four tokens with its end of line: the limit falls on line limit/4 + 1
    n = MAX_SCRIPT_TOKENS // 4 + 10
    (tmp_path / "s.froth").write_text('print "start"\n' + "x = 1\n" * n)
    for mode in ("run", "check"):
        err = error_of(tmp_path / "s.froth", mode)
        want = (MAX_SCRIPT_TOKENS - 3) // 4 + 2  # print "start" <NL> is three tokens
        assert err.loc.line == want, (err.loc.line, want)
        assert err.message.startswith(f"the script is too long: it passes {MAX_SCRIPT_TOKENS}")


def test_count_tokens_counts_what_the_parser_steps_over():
    # a comment is one token however long, a string one, `1.5e-3` one
    assert lines.count_tokens("x = 1.5e-3 // " + "z" * 1000 + "\n")[0] == 5
    assert lines.count_tokens('print "a b c", 2\n')[0] == 5


@pytest.mark.slow
def test_a_script_just_under_the_token_limit_runs(tmp_path):
    # the largest accepted script runs to its end (the limit is not off by one; slow:
    # 100,000 statements parse and run in about 10 s)
    n = MAX_SCRIPT_TOKENS // 4 - 1  # and `y = 7` with its end of line: the limit exactly
    (tmp_path / "s.froth").write_text("x = 1\n" * n + "y = 7\n")
    s = Session()
    s.open(str(tmp_path / "s.froth"))
    assert (s.variables["x"], s.variables["y"]) == (1.0, 7.0)  # ran to its last line


# ------------------------------------------------------------------ procedure depth
def _recursive(depth: int, blocks: int) -> str:
    body = "f(n - 1)"
    for i in range(blocks):
        body = ("if 1" if i % 2 else "repeat 1") + " { " + body + " }"
    return f"procedure f(n) {{\n  if n > 1 {{ {body} }}\n  count = count + 1\n}}\ncount = 0\nf({depth})\n"


@pytest.mark.parametrize("blocks", [0, 5, 30, MAX_BLOCK_DEPTH - 2])
def test_the_call_depth_is_100_wherever_the_call_sits(tmp_path, blocks):
    # 100 nested calls run (each counts once), the 101st is refused at the call itself,
    # however many blocks the call sits in (it failed at 88 in one if, 30 in 5 blocks)
    (tmp_path / "ok.froth").write_text(_recursive(MAX_CALL_DEPTH, blocks))
    s = Session()
    s.open(str(tmp_path / "ok.froth"))
    assert s.variables["count"] == MAX_CALL_DEPTH
    (tmp_path / "deep.froth").write_text(_recursive(MAX_CALL_DEPTH + 1, blocks))
    err = error_of(tmp_path / "deep.froth")
    assert err.message == "procedure calls nested more than 100 deep"
    assert err.loc.line == 2 and err.loc.text[err.loc.column - 1 :].startswith("f(n - 1)")


def test_blocks_nested_past_their_limit_are_refused_by_run_and_check(tmp_path):
    text = (
        "x = 1\n" + "if 1 {\n" * (MAX_BLOCK_DEPTH + 1) + "print x\n" + "}\n" * (MAX_BLOCK_DEPTH + 1)
    )
    (tmp_path / "s.froth").write_text(text)
    for mode in ("run", "check"):
        err = error_of(tmp_path / "s.froth", mode)
        assert err.message.startswith("blocks nested more than 50 deep")
        assert (err.loc.line, err.loc.column) == (MAX_BLOCK_DEPTH + 2, 6)  # its `{`
    ok = "if 1 {\n" * MAX_BLOCK_DEPTH + "print 1\n" + "}\n" * MAX_BLOCK_DEPTH
    (tmp_path / "ok.froth").write_text(ok)
    Session().open(str(tmp_path / "ok.froth"), commands="check")


def _chain(n: int) -> str:
    procs = [f"procedure p{i} {{ if 1 {{ p{i + 1} }} }}" for i in range(1, n)]
    return "\n".join([*procs, f"procedure p{n} {{ done = 1 }}", "done = 0", "p1"]) + "\n"


def test_check_says_what_run_says_for_a_chain_of_calls(tmp_path):
    # 100 procedures calling the next: both ok; 101: both refuse the same call, same words
    (tmp_path / "ok.froth").write_text(_chain(MAX_CALL_DEPTH))
    Session().open(str(tmp_path / "ok.froth"), commands="check")
    s = Session()
    s.open(str(tmp_path / "ok.froth"))
    assert s.variables["done"] == 1
    (tmp_path / "deep.froth").write_text(_chain(MAX_CALL_DEPTH + 1))
    ran, checked = error_of(tmp_path / "deep.froth"), error_of(tmp_path / "deep.froth", "check")
    assert str(ran) == str(checked)
    assert (ran.loc.line, ran.loc.column) == (100, 25)  # p100 calling p101


def test_check_leaves_a_recursion_to_run_time(tmp_path):
    # how deep f(n) recurses depends on n: check accepts it with a note saying so, run
    # refuses the 101st call
    (tmp_path / "r.froth").write_text("procedure f(n) { if n > 0 { f(n - 1) } }\nf(200)\n")
    opened = Session().open(str(tmp_path / "r.froth"), commands="check")
    assert opened.notes == [
        f"note: {tmp_path / 'r.froth'}:2: f calls itself (directly or through other "
        "procedures): how deep it nests depends on values known when it runs; a run refuses "
        "the call nested 101 deep"
    ]
    assert error_of(tmp_path / "r.froth").message == "procedure calls nested more than 100 deep"


# ------------------------------------------------------------------ --resume
@pytest.mark.integration
def test_resume_refuses_a_fifo_and_a_device_at_once(tmp_path):
    # a FIFO used to block (open waits for a writer), /dev/zero read 1.1 GB: both are
    # refused from their stat, exit 1, the message names the file; the timeout of 60 s
    # would end a blocked run
    (tmp_path / "s.froth").write_text("print 1\n")
    os.mkfifo(tmp_path / "ff")
    for target in ("ff", "/dev/zero"):
        r = froth_run("run", "s.froth", "--resume", target, cwd=tmp_path, timeout=60)
        assert r.returncode == 1, r.stderr
        assert f"cannot resume: {target} is not a regular file" in r.stderr
        assert "Traceback" not in r.stderr


# ------------------------------------------------------------------ the REPL through a pipe
@pytest.mark.integration
def test_piped_repl_input_keeps_its_line_numbers(tmp_path):
    # the errors on lines 6 and 8 of stdin say 6 and 8 (they said 1), after a block that
    # spans lines 3-5
    text = "x = 1\nprint x\nif x > 0 {\n  print 2\n}\nprint nope\nprint 3\nrelax -1\n"
    r = froth_run("repl", cwd=tmp_path, input=text)
    assert r.returncode == 1
    assert "<stdin>:6:7: unknown name 'nope'" in r.stderr
    assert "<stdin>:8:7: the relax time must be >= 0, not -1" in r.stderr
    assert r.stdout.split() == ["1", "2", "3"]


# ------------------------------------------------------------------ budgets (slow)
@pytest.mark.slow
@pytest.mark.integration
def test_the_largest_script_and_the_million_line_one_within_budget(tmp_path):
    # the documented budget: a script at the token limit runs (froth run: read, parse,
    # check, run) within 10 s of CPU and 500 MB; the 1,000,000-line script is refused
    # within 10 s and 500 MB too. CPU time (not wall time): the machine is shared.
    n = (MAX_SCRIPT_TOKENS - 3) // 4
    (tmp_path / "at.froth").write_text("".join(f"x = {i % 10}\n" for i in range(n)) + "print 7\n")
    (tmp_path / "million.froth").write_text("x = 1\n" * 1_000_000)
    for name, want in (("at.froth", 0), ("million.froth", 1)):
        code, cpu, peak, stderr = measured("run", name, cwd=tmp_path)
        assert code == want, stderr
        assert cpu < 10.0, (name, cpu)
        assert peak < 500e6, (name, peak)


def test_an_expression_as_deep_as_a_line_allows_runs_and_checks_alike(tmp_path):
    # 4,990 parentheses (a line of 9,985 characters, inside the line limit): run and check
    # both evaluate it (check ran out of Python's recursion at about 300 while run did not)
    (tmp_path / "s.froth").write_text("x = " + "(" * 4990 + "1" + ")" * 4990 + "\n")
    Session().open(str(tmp_path / "s.froth"), commands="check")
    s = Session()
    s.open(str(tmp_path / "s.froth"))
    assert s.variables["x"] == 1.0
    assert sys.getrecursionlimit() < PYTHON_DEPTH  # put back after the run
