"""Surface Evolver command files run in SE and in froth print the same numbers
(docs/surface-evolver.md): tests/data/se/cmds_*.txt, SE's output recorded beside them (cmds_*.se.out,
tests/data/se/README.md says how it was made). froth runs each with one `load "FILE.fe"` line
put first, through the Session the CLI uses, at default settings (the datafiles carry
froth's settings in `// froth:` lines, which SE reads as comments). When `evolver` is
installed, it is run again and must still print what was recorded."""

from __future__ import annotations

import io
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from froth.interp.session import Session

SE = Path(__file__).resolve().parent / "data" / "se"
EVOLVER = shutil.which("evolver")
CASES = [
    ("cmds_plane.txt", "plane_froth.fe"),
    ("cmds_torus.txt", "torus6.fe"),
    ("cmds_refine.txt", "plane_froth.fe"),
]
# a printf line of the command files: V (a variable), N (counts), E (energies, lengths, areas)
_TAGGED = re.compile(r"^[VNE] ")


def froth_output(cmds: str, datafile: str, tmp_path: Path) -> str:
    for name in (cmds, datafile):
        shutil.copy(SE / name, tmp_path)
    script = tmp_path / "run.froth"
    script.write_text(f'load "{datafile}"\n' + (SE / cmds).read_text())
    out, err = io.StringIO(), io.StringIO()
    s = Session(out=out, err=err)
    s.settings.set("progress", False)
    s.run_file(script)
    assert s.quit_requested  # the file's `q` ended it
    return out.getvalue()


def tagged(text: str) -> list[str]:
    return [ln for ln in text.splitlines() if _TAGGED.match(ln)]


def tables(se_out: str) -> list[list[str]]:
    """The output of each `list` and `histogram` command in SE's log (between its `Enter
    command:` line and the next)."""
    blocks, current = [], None
    for line in se_out.splitlines():
        if line.startswith("Enter command: "):
            if current:
                blocks.append(current)
            cmd = line[len("Enter command: ") :]
            current = [] if re.match(r"(list|histogram)\b", cmd) else None
        elif current is not None:
            current.append(line)
    return blocks


def same_numbers(se_line: str, froth_line: str) -> None:
    a, b = se_line.split(), froth_line.split()
    assert len(a) == len(b) and a[:2] == b[:2], (se_line, froth_line)
    for x, y in zip(a[2:], b[2:], strict=True):
        try:
            fx, fy = float(x), float(y)
        except ValueError:
            assert x == y, (se_line, froth_line)
            continue
        if se_line.startswith(("N ", "V ")):
            assert x == y, (se_line, froth_line)  # counts and script variables: exactly
        else:  # the bar SE users asked for: energies, lengths, areas within 1e-5 relative
            assert abs(fx - fy) <= 1e-5 * max(abs(fx), 1e-12), (se_line, froth_line)


@pytest.mark.parametrize("cmds,datafile", CASES)
def test_froth_prints_what_surface_evolver_printed(cmds, datafile, tmp_path):
    se_out = (SE / cmds.replace(".txt", ".se.out")).read_text()
    got = froth_output(cmds, datafile, tmp_path)
    want, have = tagged(se_out), tagged(got)
    assert len(want) >= 10  # the files print numbers (not an empty comparison)
    assert len(have) == len(want), "\n".join(have)
    for a, b in zip(want, have, strict=True):
        same_numbers(a, b)


@pytest.mark.parametrize("cmds,datafile,count", [(*CASES[0], 6), (*CASES[1], 6), (*CASES[2], 2)])
def test_list_and_histogram_tables_are_surface_evolver_s_line_for_line(
    cmds, datafile, count, tmp_path
):
    se_out = (SE / cmds.replace(".txt", ".se.out")).read_text()
    got = froth_output(cmds, datafile, tmp_path).splitlines()
    blocks = tables(se_out)
    assert len(blocks) == count  # every list and histogram of the file (none empty)
    assert all(blocks)
    start = 0
    for block in blocks:  # each SE table appears whole, in order, in froth's output
        k = next((i for i in range(start, len(got)) if got[i : i + len(block)] == block), None)
        assert k is not None, "\n".join(block)
        start = k + len(block)


def test_the_torus_hessian_energy_is_surface_evolver_s(tmp_path):
    # the energy at rest after `hessian` (Newton to the minimum with the areas held): SE
    # printed 3.47099676426892 after g 1 and five hessians (the last two unchanged); froth's
    # is the minimum of the same discrete problem (every film one edge), to rounding
    got = froth_output("cmds_torus.txt", "torus6.fe", tmp_path)
    line = next(ln for ln in got.splitlines() if ln.startswith("E hessian "))
    assert abs(float(line.split()[-1]) - 3.47099676426892) < 1e-12 * 3.471  # measured 0


@pytest.mark.integration
@pytest.mark.skipif(
    EVOLVER is None,
    reason="Surface Evolver is not installed (apt-get install -y evolver-nox evolver-doc)",
)
@pytest.mark.parametrize("cmds,datafile", CASES)
def test_evolver_still_prints_the_recorded_output(cmds, datafile, tmp_path):
    for name in (cmds, datafile):
        shutil.copy(SE / name, tmp_path)
    proc = subprocess.run(
        [EVOLVER, "-x", "-f", cmds, datafile],
        cwd=tmp_path,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=120,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "ERROR" not in out, out
    recorded = (SE / cmds.replace(".txt", ".se.out")).read_text()
    for a, b in zip(tagged(recorded), tagged(out), strict=True):
        same_numbers(a, b)  # (SE's own rounding may differ by machine: the same bar)
    assert len(tagged(out)) == len(tagged(recorded))
    assert tables(out) == tables(recorded)
