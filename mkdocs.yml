# The documentation site: `pip install -e '.[docs]'`, then `mkdocs serve` (read locally) or
# `mkdocs build --strict` (what .ci/run does).  Most pages are generated from the code at build
# time by docs/hooks.py (see docs/generate.py); the build needs no network, and neither do the
# pages: the maths renderer is MathJax 3.2.2's single-file SVG build (npm package mathjax,
# es5/tex-svg.js, Apache-2.0, its LICENSE beside it) in docs/javascripts/mathjax/, and the theme
# loads no web fonts (font: false; tests/test_docs_site.py checks that nothing is fetched).
site_name: gearsym
site_description: Symbolic-numeric toolkit for the nonsmooth vibration of a gear pair with backlash
docs_dir: docs
site_dir: site
# no site_url and page.html links instead of page/ (a folder opened from disk is a file
# listing): the built pages work opened from disk (file://) as well as served.  The search box
# needs them served (a browser does not let file:// pages read the index; Material's offline
# plugin would fetch a shim from unpkg.com)
use_directory_urls: false
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - toc.follow
    - content.code.copy
  palette:
    primary: indigo
  font: false

hooks:
  - docs/hooks.py

exclude_docs: |
  generate.py
  hooks.py
  griffe_gearsym.py

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences

extra_css:
  - stylesheets/extra.css

extra_javascript:
  - javascripts/mathjax.js
  - javascripts/mathjax/tex-svg.js

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            extensions:
              - docs/griffe_gearsym.py:GearsymDocstrings
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            heading_level: 2
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            signature_crossrefs: false

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Using the command line: command-line.md
  - The model: model.md
  - Theory: theory.md
  - Curves in two parameters: curves.md
  - CLI reference: cli.md
  - API reference: api/index.md
  - Gallery:
      - Figures: gallery.md
      - Reproduction report: reproduction.md
      - Benchmarks: benchmarks.md
  - Architecture: architecture.md
