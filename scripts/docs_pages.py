"""The docs pages the doc checks read, and which of their lines are code.

Shared by scripts/check-docs.py (the commands), scripts/check-links.py (links and anchors) and
scripts/tables.py (generated tables): one list of pages, one reading of ``` fences.
"""
import pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", ROOT / "analysis/README.md", *sorted((ROOT / "docs").glob("*.md"))]


def line_kinds(lines):
    """(index from 0, line, kind) per line: kind "fence" for a ``` line, "code" inside a fenced
    block, "text" elsewhere."""
    fenced = False
    for i, line in enumerate(lines):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            yield i, line, "fence"
        else:
            yield i, line, "code" if fenced else "text"
