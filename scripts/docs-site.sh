#!/usr/bin/env bash
# Build the docs site (mkdocs.yml: docs/ as pages, the Python API reference generated from the
# package's docstrings) into target/site with every warning an error (--strict). Run by
# scripts/test.sh; open target/site/index.html.
set -euo pipefail
cd "$(dirname "$0")/.."
py=$(scripts/ensure-venv.sh)
# Not --quiet: it hides the warnings from --strict too. The INFO lines (links into the
# repository, outside the site: scripts/check-links.py checks those) are left out.
"$py" -m mkdocs build --strict --site-dir target/site 2>&1 | { grep -v '^INFO ' || true; } >&2
echo "docs site: target/site/index.html" >&2
