#!/usr/bin/env python3
"""Check the commands the docs show (README.md, docs/*.md, analysis/README.md).

Every `spikenav SUBCOMMAND …` written in them, in a code block or inline code, must name a real
subcommand and only flags that its `--help` lists, and every repository file it names
(models/…, experiments/…, protocols/…) must exist. The cheap ones in code blocks (`run`,
`layout`, `bench`, `protocol`) are also run as written, from a scratch folder outside the
repository holding only links to models/, experiments/ and protocols/ (so they work from any
folder that has the model files, with `spikenav` found on PATH). Expensive commands
(experiments, validation) are checked but not run; `--list` prints what is run and what is
only checked.

    scripts/check-docs.py [--bin PATH] [--list]

Exit 1 listing every problem. Run by tests/cli_docs.rs (seconds).
"""
import argparse
import os
import pathlib
import re
import shlex
import subprocess
import sys
import tempfile

from docs_pages import DOCS, ROOT, line_kinds  # noqa: E402
RUN = {"run", "layout", "bench", "protocol"}
FILE = re.compile(r"^(models|experiments|protocols)/[\w./-]+\.toml$")


def commands(path):
    """(line number, command text, in a code block) of every `spikenav …` in a Markdown file."""
    out = []
    for i, line, kind in line_kinds(path.read_text().splitlines()):
        n = i + 1
        if kind == "fence":
            continue
        if kind == "code":
            text = line.split("  #")[0].strip()
            if text.startswith("spikenav "):
                out.append((n, text, True))
            continue
        for span in re.findall(r"`([^`]+)`", line):
            if span.startswith("spikenav ") and len(span.split()) > 1:
                out.append((n, span, False))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(ROOT / "target/release/spikenav"))
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args()
    bin_dir = str(pathlib.Path(a.bin).resolve().parent)
    env = dict(os.environ, PATH=bin_dir + os.pathsep + os.environ["PATH"])
    helps, problems, ran, checked = {}, [], [], []

    def help_of(sub):
        if sub not in helps:
            r = subprocess.run([a.bin, sub, "--help"], capture_output=True, text=True)
            helps[sub] = r.stdout if r.returncode == 0 else None
        return helps[sub]

    scratch = pathlib.Path(tempfile.mkdtemp(prefix="spikenav-docs-"))
    for d in ["models", "experiments", "protocols"]:
        (scratch / d).symlink_to(ROOT / d)
    for doc in DOCS:
        for n, text, fenced in commands(doc):
            where = f"{doc.relative_to(ROOT)}:{n}: {text}"
            try:
                words = shlex.split(text)
            except ValueError:
                words = text.split()
            sub = words[1]
            h = help_of(sub)
            if h is None:
                problems.append(f"{where}: `{sub}` is not a spikenav subcommand")
                continue
            for w in words[2:]:
                flag = w.split("=")[0]
                if flag.startswith("--") and not re.search(re.escape(flag) + r"\b", h):
                    problems.append(f"{where}: `{sub} --help` lists no {flag}")
                # `mine.toml` is the file the reader writes (README "Adding a model").
                if FILE.match(w) and "/mine." not in w and not (ROOT / w).is_file():
                    problems.append(f"{where}: no file {w}")
            if fenced and sub in RUN and not any(x in text for x in "…$<>|"):
                r = subprocess.run(words, cwd=scratch, env=env, capture_output=True, text=True, timeout=120)
                if r.returncode != 0:
                    problems.append(f"{where}: exit {r.returncode}: {r.stderr.strip()[-300:]}")
                ran.append(where)
            else:
                checked.append(where)
    if a.list:
        print("run as written:\n  " + "\n  ".join(ran))
        print("checked (subcommand, flags, files), not run:\n  " + "\n  ".join(checked))
    print(f"{len(ran)} commands run, {len(checked)} checked without running, {len(problems)} problems")
    for p in problems:
        print("PROBLEM", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
