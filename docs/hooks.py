"""mkdocs hooks: put the generated pages (``docs/generate.py``) into the build.

Registered in ``mkdocs.yml`` under ``hooks:``.  A hook module rather than a plugin dependency
(mkdocs-gen-files, mkdocs-macros): the pages are plain functions of the code that tests call
without mkdocs, and ``File.generated`` hands their text to mkdocs without writing into
``docs/`` (so ``mkdocs serve`` does not rebuild in a loop and nothing generated is committed).

* ``on_config``: the API section of the nav is filled with one page per package of gearsym
  (whatever packages exist); with ``GEARSYM_MATHJAX_DIR`` set to a MathJax 3 ``es5`` folder the
  pages load MathJax from a copy inside the site instead of the CDN (reading offline).
* ``on_files``: every generated page and the gallery's figures join the build.
* ``on_post_build``: every option of every command and every model-file key must appear in the
  built HTML of the CLI and model pages, else the build fails.
"""

from __future__ import annotations

import argparse
import html
import os
import re
import sys
from pathlib import Path

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File

sys.path.insert(0, str(Path(__file__).resolve().parent))
import generate  # noqa: E402  (docs/generate.py)

_MATHJAX_CDN = "https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js"


def on_config(config, **kwargs):
    nav = config.get("nav") or []
    for i, item in enumerate(nav):
        if isinstance(item, dict) and "API reference" in item:
            nav[i] = {"API reference": [{"Overview": "api/index.md"}]
                      + [{page: f"api/{page}.md"} for page in generate.api_packages()]}
    local = os.environ.get("GEARSYM_MATHJAX_DIR")
    if local:
        config["extra_javascript"] = [
            type(js)("javascripts/mathjax/tex-mml-chtml.js") if str(js) == _MATHJAX_CDN else js
            for js in config["extra_javascript"]]
    return config


def on_files(files, config, **kwargs):
    for rel, text in generate.pages().items():
        if files.get_file_from_path(rel) is not None:
            files.remove(files.get_file_from_path(rel))
        files.append(File.generated(config, rel, content=text))
    for rel, path in generate.figure_files().items():
        files.append(File.generated(config, rel, abs_src_path=str(path)))
    local = os.environ.get("GEARSYM_MATHJAX_DIR")
    if local:
        root = Path(local)
        for p in root.rglob("*"):
            if p.is_file():
                files.append(File.generated(config, "javascripts/mathjax/" + p.relative_to(root).as_posix(),
                                            abs_src_path=str(p)))
    return files


def on_page_markdown(markdown, page, config, files, **kwargs):
    """Expand ``<!-- gearsym:NAME -->`` markers of the hand-written pages (``generate.expand_markers``)."""
    return generate.expand_markers(markdown)


def _text(path: Path) -> str:
    return html.unescape(re.sub(r"<[^>]+>", "", path.read_text()))


def on_post_build(config, **kwargs):
    from gearsym.cli import build_parser
    from gearsym.model.toml import SCHEMA

    site = Path(config["site_dir"])
    page = "{}/index.html" if config["use_directory_urls"] else "{}.html"
    cli, model = _text(site / page.format("cli")), _text(site / page.format("model"))
    missing = []
    stack = [build_parser()]
    while stack:
        p = stack.pop()
        for a in p._actions:
            if isinstance(a, argparse._SubParsersAction):
                stack.extend(a.choices.values())
            missing += [o for o in a.option_strings if o not in cli]
    missing += [k for k, *_ in SCHEMA if k not in model]
    if missing:
        raise PluginError(f"built reference lacks: {', '.join(sorted(set(missing)))}")
