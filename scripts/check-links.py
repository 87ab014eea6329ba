#!/usr/bin/env python3
"""Check the links and images of the docs (README.md, docs/*.md, analysis/README.md).

Every relative Markdown link or image `[text](path#anchor)` must name a file that exists,
resolved from the folder of the page that holds it (`docs/figures/x.png` from the README,
`figures/x.png` from docs/), and its `#anchor`, if any, a heading of the target page (GitHub's
anchors: lower case, punctuation dropped, spaces as hyphens). Web links are not followed.

    scripts/check-links.py

Exit 1 naming every broken link as file:line. Run by tests/docs_tables.rs (well under a second).
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", ROOT / "analysis/README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def slug(heading):
    """GitHub's anchor of a heading."""
    s = re.sub(r"[`*]", "", heading.strip().lower())
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def anchors(path):
    out, fenced, seen = set(), False, {}
    for line in path.read_text().splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
        elif not fenced and re.match(r"#{1,6} ", line):
            a = slug(line.lstrip("#"))
            n = seen.get(a, 0)
            seen[a] = n + 1
            out.add(a if n == 0 else f"{a}-{n}")
    return out


def main():
    problems = []
    for doc in DOCS:
        fenced = False
        for n, line in enumerate(doc.read_text().splitlines(), 1):
            if line.lstrip().startswith("```"):
                fenced = not fenced
            if fenced:
                continue
            for target in LINK.findall(re.sub(r"`[^`]*`", "", line)):
                if re.match(r"[a-z]+:", target):
                    continue
                file, _, anchor = target.partition("#")
                dest = (doc.parent / file).resolve() if file else doc
                where = f"{doc.relative_to(ROOT)}:{n}: ({target})"
                if not dest.exists():
                    problems.append(f"{where}: no file {file}")
                elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
                    problems.append(f"{where}: {dest.relative_to(ROOT)} has no heading #{anchor}")
    for p in problems:
        print("BROKEN", p)
    print(f"{len(problems)} broken links")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
