"""Shared test fixtures.

The regression data lives in ``../shared`` beside the checkout (as in CI); the
tests read it in place and never copy it into the repository.
"""
from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
ORACLE = SHARED / "oracle"
LEGACY_CASES = SHARED / "legacy-cases"
SLIDERS = SHARED / "data" / "sliders"
FILEPROC_SAMPLES = SHARED / "data" / "fileproc-samples"


def complete_rows(d: Path) -> dict:
    """The time-history tables of a run folder by file stem, after asserting that every
    output file of the deck's options exists and ends with a complete row of the right
    width (an interrupted or failed run must leave no partial row)."""
    from cml_dluls.io.deck import read_deck
    from cml_dluls.io.outputs import OutputOptions, files_for_options
    from cml_dluls.io.tables import read_table
    rows = {}
    for spec in files_for_options(OutputOptions.from_deck(read_deck(d))):
        p = d / spec.filename
        assert p.is_file(), spec.filename
        text = p.read_text()
        assert text == "" or text.endswith("\n"), spec.filename
        if text:
            tab = read_table(p)
            assert tab.shape[1] == len(spec.columns), spec.filename
            rows[spec.stem] = tab
    return rows


def _require_shared() -> Path:
    if not SHARED.is_dir():
        raise RuntimeError(f"the shared regression data is missing: expected {SHARED}")
    return SHARED


@pytest.fixture(scope="session")
def shared() -> Path:
    return _require_shared()


@pytest.fixture
def case_copy(tmp_path):
    """Copy a shared case's input files (not its expected outputs) into a temp dir."""
    def _copy(src: Path) -> Path:
        dst = tmp_path / src.name
        dst.mkdir()
        for f in src.iterdir():
            if f.is_file():
                shutil.copy2(f, dst / f.name)
        return dst
    return _copy


def compare_until(case: Path, key: str = "compare-until") -> float:
    """The ``compare-until`` time (or another ``key:`` line) of an oracle case README."""
    m = re.search(rf"^{key}:\s*([0-9.eE+-]+)", (case / "README.md").read_text(), re.M)
    assert m, f"{case}: no {key} line"
    return float(m.group(1))
