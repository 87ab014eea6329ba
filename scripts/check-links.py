#!/usr/bin/env python3
"""Check the links and images of the docs (README.md, docs/*.md, analysis/README.md).

Every relative Markdown link or image `[text](path#anchor)` must name a file that exists,
resolved from the folder of the page that holds it (`docs/figures/x.png` from the README,
`figures/x.png` from docs/), and its `#anchor`, if any, a heading of the target page (GitHub's
anchors: lower case, punctuation dropped, spaces as hyphens). Web links are not followed.

    scripts/check-links.py

Exit 1 naming every broken link as file:line. Run by tests/docs_tables.rs (well under a second).
"""
import re
import sys

from docs_pages import DOCS, ROOT, line_kinds
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def slug(heading):
    """GitHub's anchor of a heading."""
    s = re.sub(r"[`*]", "", heading.strip().lower())
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def anchors(path):
    out, seen = set(), {}
    for _, line, kind in line_kinds(path.read_text().splitlines()):
        if kind == "text" and re.match(r"#{1,6} ", line):
            a = slug(line.lstrip("#"))
            n = seen.get(a, 0)
            seen[a] = n + 1
            out.add(a if n == 0 else f"{a}-{n}")
    return out


def main():
    problems = []
    for doc in DOCS:
        for i, line, kind in line_kinds(doc.read_text().splitlines()):
            if kind != "text":
                continue
            n = i + 1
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
