"""The project's own documentation (docs/*.md) covers what the code cites.

* every numerics switch of :class:`cml_dluls.profiles.NumericsProfile` has a heading in
  ``docs/numerics.md`` that names it in backticks (a new switch without documentation fails);
* every ``docs/<file>.md §N.M`` cited in ``cml_dluls/`` and ``mfiles_py/`` is a heading of that
  document, and every ``docs/numerics.md, switch `name``` names a documented switch;
* the package cites its own docs, not the specification files of the regression data.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from cml_dluls.profiles import NumericsProfile

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
PACKAGES = ("cml_dluls", "mfiles_py")

HEADING = re.compile(r"^#{1,6}\s+(\d+(?:\.\d+)*)\.?\s")
#: ``docs/numerics.md §8.4`` (also with the file name in single or double backticks)
CITATION = re.compile(r"docs/([A-Za-z0-9_-]+)\.md`{0,2}\s*§\s*(\d+(?:\.\d+)*)")
#: ``docs/numerics.md, switch `name` `` (single or double backticks)
SWITCH_CITATION = re.compile(r"docs/numerics\.md`{0,2},?\s+switch\s+`{1,2}([A-Za-z0-9_]+)`")
#: the specification files of the regression data (``../shared/spec``), which the package
#: must not cite (tests may), with or without their ``.md``
SPEC_CITATION = re.compile(r"(legacy-numerics|cmlair-vs-lulshock|legacy-inputs|legacy-outputs|"
                           r"rail-dat|dynamics-def-v51|ansys-substructure|fe-refinement)\b"
                           r"|PATCHES\.md|shared/spec")


def section_numbers(doc: Path) -> set[str]:
    """The section numbers of the headings of a markdown file ("6", "6.3", "18.2.1", ...)."""
    out = set()
    for line in doc.read_text(encoding="utf-8").splitlines():
        m = HEADING.match(line)
        if m:
            out.add(m.group(1))
    return out


def switch_headings() -> list[str]:
    return [line for line in (DOCS / "numerics.md").read_text(encoding="utf-8").splitlines()
            if line.startswith("#")]


def source_files():
    for pkg in PACKAGES:
        yield from sorted((REPO / pkg).rglob("*.py"))


def _joined(path: Path) -> str:
    """File text with line breaks inside comments/docstrings joined, so that a citation split
    over two lines ("docs/numerics.md\\n    §8.4") is still found."""
    return re.sub(r"\s*\n\s*(?:#\s*)?", " ", path.read_text(encoding="utf-8"))


def test_docs_exist():
    for name in ("numerics.md", "file-formats.md", "architecture.md", "cli.md"):
        assert (DOCS / name).is_file(), name


@pytest.mark.parametrize("name", NumericsProfile.switch_names())
def test_every_switch_has_a_heading_in_numerics(name):
    """Only switches that exist in profiles.py are checked; the docs may already describe
    switches that are still being added."""
    tick = f"`{name}`"
    assert any(tick in h for h in switch_headings()), (
        f"numerics switch {name!r} has no heading naming {tick} in docs/numerics.md §16")


def test_numerics_keeps_the_reference_section_numbers():
    nums = section_numbers(DOCS / "numerics.md")
    expected = {str(n) for n in range(1, 19)} | {
        "2.1", "2.2", "2.3", "2.4", "4.1", "4.2", "4.3", "4.4", "4.5", "5.1", "5.2", "5.3", "5.4",
        "6.1", "6.2", "6.3", "6.4", "6.5", "6.6", "6.7", "7.1", "7.2", "8.1", "8.2", "8.3", "8.4",
        "8.5", "9.1", "9.2", "9.3", "9.4", "9.5", "9.6", "9.7", "12.1", "12.2", "12.3", "12.4",
        "18.1", "18.2", "18.2.1", "18.2.2"}
    assert expected <= nums, sorted(expected - nums)


def test_cited_sections_exist():
    sections = {doc.stem: section_numbers(doc) for doc in DOCS.glob("*.md")}
    missing = []
    for path in source_files():
        for m in CITATION.finditer(_joined(path)):
            doc, num = m.group(1), m.group(2)
            if num not in sections.get(doc, set()):
                missing.append(f"{path.relative_to(REPO)}: docs/{doc}.md §{num}")
    assert not missing, "citations of missing doc sections:\n" + "\n".join(sorted(set(missing)))


def test_cited_switches_are_documented():
    headings = "\n".join(switch_headings())
    missing = []
    for path in source_files():
        for m in SWITCH_CITATION.finditer(_joined(path)):
            if f"`{m.group(1)}`" not in headings:
                missing.append(f"{path.relative_to(REPO)}: switch `{m.group(1)}`")
    assert not missing, "citations of undocumented switches:\n" + "\n".join(sorted(set(missing)))


def test_package_does_not_cite_the_specification_files():
    """The installed package must not need ../shared: its comments cite docs/*.md.
    Reports every remaining citation (file:line) of a specification file."""
    found = []
    for path in source_files():
        for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
            for m in SPEC_CITATION.finditer(line):
                found.append(f"{path.relative_to(REPO)}:{k}: {m.group(0)}")
    assert not found, (f"{len(found)} citations of the specification files remain:\n"
                       + "\n".join(found))


def test_docs_do_not_need_the_regression_data():
    for doc in DOCS.glob("*.md"):
        text = doc.read_text(encoding="utf-8")
        assert "../shared" not in text and "shared/spec" not in text, doc.name
