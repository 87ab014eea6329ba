# The docs as a browsable site: scripts/docs-site.sh builds docs/ into target/site with
# `mkdocs build --strict` (every warning an error), inside scripts/test.sh. The Python API
# reference (docs/python.md) is generated from the package's docstrings by mkdocstrings, read
# statically from python/ (the compiled core through its stub, spikenav/_native.pyi).
site_name: spikenav
site_description: Spiking and rate-based reinforcement-learning navigation (Strösslin & Gerstner 2003)
docs_dir: docs
site_dir: target/site
use_directory_urls: false
theme:
  name: readthedocs
nav:
  - Home: index.md
  - Python: python.md
  - The model: model.md
  - Mechanisms: mechanisms.md
  - Validation: validation.md
  - Experiments: experiments.md
  - Results: results.md
  - Fig. 2 reference figures: fig2-reference.md
  - Trace lab: trace-lab.md
  - Interoperability: interop.md
  - File layout: file-layout.md
  - Writing and refusing files: output-rules.md
  - Speed: speed.md
  - Tests: tests.md
  - Code layout: code-layout.md
validation:
  # The pages link into the repository (../src/…, ../analysis/…), outside the site;
  # scripts/check-links.py checks every such link in tests/docs_tables.rs. Anchors and links
  # between pages are mkdocs' to check, as warnings (errors with --strict).
  links:
    not_found: info
    absolute_links: info
    unrecognized_links: info
    anchors: warn
markdown_extensions:
  - tables
  - toc:
      permalink: true
      # GitHub's anchors (lower case, Unicode kept), so `model.md#3-…` links work on both.
      slugify: !!python/object/apply:pymdownx.slugs.slugify {kwds: {case: lower}}
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
