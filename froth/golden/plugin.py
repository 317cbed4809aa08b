"""The pytest plugin of golden outputs: every ``S.froth`` with an ``S.golden.json`` beside it,
under the paths pytest collects (its arguments, or ``testpaths``), is one test that runs the
script and fails with the per-key report of what moved (froth.golden.check).

Installed with froth as the ``pytest11`` entry point ``froth.golden.plugin`` and on by
default; ``-p no:froth.golden.plugin`` turns it off, ``-p froth.golden.plugin`` loads it
where froth's entry point is not installed. ``--froth-golden-record`` re-records each
collected script instead of checking it (as ``froth golden record --force``).

Each script runs in a fresh temporary folder (its outputs land there; the inputs it names
are still found beside the script). Loading the plugin imports froth (about a second of CPU
in every pytest session of an environment with froth installed; the kernels are compiled
only when a golden test runs one, and cached).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

from froth import golden
from froth.errors import FrothError

SUFFIX = golden.SUFFIX


def pytest_addoption(parser):
    group = parser.getgroup("froth golden")
    group.addoption(
        "--froth-golden-record",
        action="store_true",
        default=False,
        help="re-record each collected S.froth's S.golden.json (keeping its about, given and "
        "strict) instead of checking it; review the diff",
    )


def pytest_collect_file(file_path: Path, parent):
    if file_path.suffix == ".froth" and file_path.with_name(file_path.stem + SUFFIX).exists():
        return GoldenFile.from_parent(parent, path=file_path)
    return None


class GoldenFailure(Exception):
    """A golden check that found values moved (its text is the report)."""


class GoldenFile(pytest.File):
    def collect(self):
        yield GoldenItem.from_parent(self, name="golden")


class GoldenItem(pytest.Item):
    def runtest(self) -> None:
        script = Path(self.path).resolve()
        here = os.getcwd()
        with tempfile.TemporaryDirectory(prefix="froth-golden-") as tmp:
            os.chdir(tmp)
            try:
                if self.config.getoption("froth_golden_record"):
                    golden.record(script, force=True)
                    return
                report = golden.check(script)
            except FrothError as err:  # the script itself failed: its message and caret
                raise GoldenFailure(str(err)) from None
            finally:
                os.chdir(here)
        if not report.ok:
            raise GoldenFailure(report.text(script.read_text(encoding="utf-8")))

    def repr_failure(self, excinfo, style=None):
        if isinstance(excinfo.value, GoldenFailure):
            return str(excinfo.value)
        return super().repr_failure(excinfo, style=style)

    def reportinfo(self):
        return self.path, 0, f"golden: {self.path.name}"
