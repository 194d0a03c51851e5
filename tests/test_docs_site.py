"""The documentation site's generated pages (docs/generate.py) cover what they claim to cover.

The generator functions are called directly (no mkdocs needed: the test extra stays as it is;
.ci/run builds the site itself with ``mkdocs build --strict``).  Each check compares a page with
the thing it documents, read here independently: argparse's own actions, the SCHEMA rows, the
README, REPORT.md, the LaTeX document of the derivation.
"""

import argparse
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs"))
import generate  # noqa: E402  (docs/generate.py)


def _commands(parser, words=("gearsym",)):
    """(words, parser) of every (sub-)command, walked with argparse's public-ish attributes."""
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            for name, sub in a.choices.items():
                yield words + (name,), sub
                yield from _commands(sub, words + (name,))


def _sections(page: str) -> dict[str, str]:
    """Command line -> the text of its section on the CLI page."""
    parts = re.split(r"^## (gearsym[^{\n]*?) \{#[^}]*\}$", page, flags=re.M)
    return {parts[i].strip(): parts[i + 1] for i in range(1, len(parts), 2)}


def _row(section: str, option: str) -> str:
    rows = [ln for ln in section.splitlines() if ln.startswith("| ") and f"`{option}`" in ln.split(" | ")[0]]
    assert len(rows) == 1, (option, rows)
    return rows[0]


def _check_cli_page(page: str, parser) -> int:
    sections = _sections(page)
    n = 0
    for words, sub in _commands(parser):
        cmd = " ".join(words)
        assert cmd in sections, f"{cmd} has no section"
        for a in sub._actions:
            for opt in a.option_strings:
                row = _row(sections[cmd], opt)
                n += 1
                d = a.default
                if isinstance(d, bool) or d is None or d is argparse.SUPPRESS:
                    continue
                shown = " ".join(f"{x:g}" for x in d) if isinstance(d, (tuple, list)) else (
                    f"{d:g}" if isinstance(d, float) else str(d))
                assert f"`{shown}`" in row, (cmd, opt, d, row)
                if a.help and a.help is not argparse.SUPPRESS:
                    assert a.help.split("%")[0].replace("|", "\\|").strip()[:30] in row, (cmd, opt)
    return n


def test_cli_reference_has_every_command_option_and_default(tmp_path):
    from gearsym.cli import build_parser

    (path,) = generate.write_all(tmp_path, only=("cli.md",))
    n = _check_cli_page(path.read_text(), build_parser())
    assert n >= 100  # 12 commands with a dozen options each on main


def test_cli_reference_walks_whatever_parsers_exist():
    """A command, a nested sub-command and an option the generator has never seen are documented."""
    parser = argparse.ArgumentParser(prog="gearsym")
    sub = parser.add_subparsers()
    new = sub.add_parser("response", help="frequency response")
    new.add_argument("--force", action="store_true", help="overwrite")
    new.add_argument("--omega-range", nargs=2, type=float, default=(0.4, 1.2), help="sweep range")
    g = new.add_argument_group("units")
    g.add_argument("--module-mm", type=float, default=2.5, help="normal module")
    deeper = new.add_subparsers().add_parser("plot", help="plot it")
    deeper.add_argument("--dpi", type=int, default=150, help="resolution")
    page = generate.cli_reference(parser)
    # -h/--help twice, --force, --omega-range, --module-mm, --dpi
    assert _check_cli_page(page, parser) == 2 * 2 + 4
    assert "**Units**" in page and "[`gearsym response plot`](#gearsym-response-plot)" in page


def test_model_page_has_every_schema_key(tmp_path):
    from gearsym.model.toml import SCHEMA

    (path,) = generate.write_all(tmp_path, only=("model.md",))
    page = path.read_text()
    keys = page[page.index("## Model-file keys"):page.index("## Shipped examples")]
    rows = {ln.split(" | ")[0][2:]: ln for ln in keys.splitlines() if ln.startswith("| `")}
    for key, *rest in SCHEMA:
        row = rows[f"`{key}`"]
        for cell in rest:  # form, type, default (with the allowed range), meaning
            assert f" {cell.replace('|', chr(92) + '|')} " in row, (key, cell)
    assert len(rows) == len(SCHEMA)


def test_model_key_table_takes_new_schema_rows_and_columns():
    schema = (("gear.module", "gear", "float > 0", "-", "normal module m_n (mm)", "mm"),)
    table = generate.model_keys(schema)
    assert "| `gear.module` | gear | float > 0 | - | normal module m_n (mm) | mm |" in table
    assert table.splitlines()[0].count("|") == 7


def test_model_page_renders_every_shipped_example(tmp_path):
    page = generate.model_page()
    for f in sorted((ROOT / "gearsym" / "examples").glob("*.toml")):
        assert f"### gearsym/examples/{f.name}" in page
        assert f.read_text().rstrip("\n") in page  # the file itself, as shipped
    # gear_general.toml has contact damping: tr A is 0 in the gap region, -2 xi in contact
    general = page[page.index("### gearsym/examples/gear_general.toml"):]
    general = general[:general.index("### ", 5)] if "### " in general[5:] else general
    assert r"| $- 2 \xi$ |" in general and "| $0$ |" in general


def test_getting_started_installs_as_the_readme_says():
    """Getting started's Install section holds the README's Quick start commands as plain text
    (a repository host shows the page unexpanded), and links no page that only the build makes."""
    readme = (ROOT / "README.md").read_text()
    page = (ROOT / "docs" / "getting-started.md").read_text()
    install = page[page.index("## Install"):].split("\n## ")[0]
    quick = readme[readme.index("## Quick start"):].split("\n## ")[0]
    commands = re.findall(r"```bash\n(.*?)```", quick, flags=re.S)[0]
    assert "<!-- gearsym:" not in install and f"```bash\n{commands}```" in install
    for target in re.findall(r"\]\(([^)#]+)", page):
        assert (ROOT / "docs" / target).is_file(), target


def test_markers_include_the_readme_sections():
    """The command-line page shows the README's exit statuses."""
    readme = (ROOT / "README.md").read_text()
    for page, title in (("command-line.md", "## Exit status"),):
        text = generate.expand_markers((ROOT / "docs" / page).read_text())
        assert "<!-- gearsym:" not in text
        body = readme[readme.index(title):].split("\n## ")[0].splitlines()[1:]
        assert len([ln for ln in body if ln.strip()]) >= 3
        for line in body:
            assert line in text, (page, line)


def test_command_line_page_lists_every_physical_input():
    """The units section's table is gearsym.physical.scaling.INPUTS: each input (and alias), the
    parameter it is and its printed unit, in one row."""
    from gearsym.physical.scaling import ALIASES, INPUTS

    text = generate.expand_markers((ROOT / "docs" / "command-line.md").read_text())
    rows = [ln for ln in text.splitlines() if ln.startswith("| `") and "`--param`" not in ln]
    for name, (param, _, unit) in INPUTS.items():
        row = next(r for r in rows if r.startswith(f"| `{name}`"))
        assert f"`{param}`" in row and f"`{unit}`" in row
        for alias in (a for a, n in ALIASES.items() if n == name):
            assert f"`{alias}`" in row


def test_model_page_key_table_is_the_schema():
    """The model page holds the key table: one row per SCHEMA entry, formatted here independently."""
    from gearsym.model.toml import SCHEMA

    def cell(x):
        return str(x).replace("|", "\\|")

    lines = ["| key | form | type | default | meaning |", "| --- | --- | --- | --- | --- |"]
    lines += [f"| `{k}` | {cell(w)} | {cell(ty)} | {cell(d)} | {cell(m)} |" for k, w, ty, d, m in SCHEMA]
    assert "\n".join(lines) + "\n" in generate.model_page()


def test_gallery_shows_every_figure_with_its_commands():
    page = generate.gallery_page()
    report = (ROOT / "reports" / "REPORT.md").read_text()
    pngs = sorted((ROOT / "reports" / "figures").glob("*.png"))
    assert pngs
    for png in pngs:
        assert f"![{png.stem}](figures/{png.name})" in page
    assert set(generate.figure_files()) == {f"figures/{p.name}" for p in pngs}
    sections = dict(re.findall(r"^## (\S+)\n(.*?)(?=^## |\Z)", page, flags=re.M | re.S))
    for line in report.splitlines():
        m = re.match(r"\| (C\d\d) \| [^|]*Fig\. 19[^|]*\|", line)
        if m:  # a claim citing Fig. 19: its id and its command are under fig19_*
            command = re.findall(r"`(gearsym [^`]*)`", line)[0]
            sec = next(v for k, v in sections.items() if k.startswith("fig19"))
            assert m.group(1) in sec and command in sec


def test_included_report_tables_keep_their_columns():
    """reports/benchmarks.md has |x - y| in cells: every row of the page has the header's columns."""
    for name in ("benchmarks.md", "REPORT.md"):
        text = generate.included(name)
        assert text.replace("\\|", "|") == (ROOT / "reports" / name).read_text().replace("\\|", "|")
        header = None
        for line in text.splitlines():
            if not line.startswith("|"):
                header = None
                continue
            n = len(re.findall(r"(?<!\\)\|", line))
            header = header or n
            assert n == header, (name, line)


def test_api_pages_cover_every_module():
    import pkgutil

    import gearsym

    mods = {m.name for m in pkgutil.walk_packages(gearsym.__path__, prefix="gearsym.")} - {"gearsym.__main__"}
    text = "\n".join(generate.api_pages().values())
    assert {m for m in mods if f"::: {m}\n" not in text} == set()


def test_package_layout_lists_every_module():
    import pkgutil

    import gearsym

    table = generate.package_layout()
    for m in pkgutil.walk_packages(gearsym.__path__, prefix="gearsym."):
        if not m.name.endswith("__main__"):
            assert f"[`{m.name}`]" in table


def test_theory_page_has_every_formula_of_the_derivation():
    """Each display of derivations/gear_pair.tex is a $$ block of the page, each table a table."""
    from gearsym.symbolic.derivation import build_derivation

    doc = build_derivation()
    latex = doc.to_latex()
    md = generate.derivation_markdown(doc)
    displays = len(re.findall(r"\\begin\{(?:equation|align)\*\}", latex))
    assert md.count("$$\n") == 2 * displays
    assert len(re.findall(r"^\|(?: --- \|)+$", md, flags=re.M)) == latex.count(r"\midrule")
    for sec in doc.sections:
        assert "## " + generate.latex_prose(sec.title) in md
    assert md.count('!!! success "Check passed"') == sum(ok for _, ok, _ in doc.checks()) == len(doc.checks())
    assert "\\texttt" not in md and "\\textbf" not in md and "\\ref{" not in md


@pytest.mark.parametrize("text, expected", [
    ("see `x`: :func:`gearsym.a.b` and :class:`~gearsym.model.Model`", "see `x`: `gearsym.a.b` and `Model`"),
    ("Formula::\n\n    x = 1", "Formula:\n\n    x = 1"),
    ("Text.\n>>> 1 + 1\n2\n\nMore.", "Text.\n\n```pycon\n>>> 1 + 1\n2\n```\n\nMore."),
    ("Returns\n-------\nint\n>>> f()\n1", "Returns\n-------\nint\n\nExamples\n--------\n>>> f()\n1"),
    ("Example\n-------\n>>> f()\n1", "Examples\n--------\n>>> f()\n1"),
])
def test_griffe_extension_markdown(text, expected):
    assert generate.markdown_docstring(text) == expected


# ------------------------------------------------------------------ the site works offline


def _external(url: str) -> bool:
    return bool(re.match(r"^(https?:)?//", url.strip()))


def test_the_site_fetches_nothing_from_the_network():
    """Scripts, stylesheets and fonts of mkdocs.yml are files of docs/ (MathJax vendored, the
    theme's web fonts off), so the pages opened from disk render their formulas offline."""
    import yaml

    cfg = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    assert cfg["theme"].get("font") is False  # Material would load Roboto from Google Fonts
    assert cfg.get("use_directory_urls") is False  # a link to page/ opened from disk lists a folder
    assets = [*cfg.get("extra_javascript", []), *cfg.get("extra_css", [])]
    assets = [a if isinstance(a, str) else a["path"] for a in assets]
    assert assets and not [a for a in assets if _external(a)], assets
    for a in assets:
        assert (ROOT / "docs" / a).is_file(), a
    renderer = [a for a in assets if a.endswith("tex-svg.js")]
    assert renderer, "no maths renderer among the site's scripts"
    assert (ROOT / "docs" / renderer[0]).stat().st_size > 1_000_000  # the build itself, not a loader
    assert "Apache License" in (ROOT / "docs" / renderer[0]).with_name("LICENSE").read_text()
    # nor do the site's own scripts and stylesheets pull anything in (url(), @import, loaders)
    for a in assets:
        if "mathjax/" in a:
            continue
        text = (ROOT / "docs" / a).read_text()
        assert not re.findall(r"(?:url\(|@import|src\s*=)\s*['\"]?(?:https?:)?//", text), a


def test_built_pages_reference_no_external_script_style_or_font():
    """The built HTML has no <script src> or <link href> off the machine.  The suite does not
    build the site (mkdocs is the docs extra): give a build's folder in GEARSYM_BUILT_SITE, e.g.
    after ``mkdocs build --strict -d /tmp/site``; skipped otherwise."""
    import os

    site = Path(os.environ.get("GEARSYM_BUILT_SITE", "")) if os.environ.get("GEARSYM_BUILT_SITE") else None
    pages = sorted(site.rglob("*.html")) if site is not None and site.is_dir() else []
    if not pages:
        pytest.skip("no built site given (GEARSYM_BUILT_SITE=folder of a mkdocs build)")
    bad = []
    for page in pages:
        html = page.read_text(errors="replace")
        for tag in re.findall(r"<(?:script|link)\b[^>]*>", html):
            for url in re.findall(r"\b(?:src|href)=[\"']?([^\"' >]+)", tag):
                if _external(url) and ("<script" in tag or re.search(r"stylesheet|preload|font", tag)):
                    bad.append((page.name, url))
    assert not bad, bad[:5]


def test_curves_page_prints_the_defining_systems_from_sympy():
    import sympy as sp

    from gearsym.symbolic.curves import defining_systems, linear_grazing_curve

    page = generate.curves_page()
    for eqs, unknowns in defining_systems().values():
        assert sp.latex(unknowns) in page
        for e in eqs:
            assert f"$$\n{sp.latex(e)}\n$$" in page
    assert sp.latex(linear_grazing_curve()) in page
    assert "grazing-pd" in page and "grazing-fold" in page
    from gearsym.numeric.maps.curves import SMOOTH_CODIM2
    from gearsym.symbolic.curves import normal_form_coefficients

    for e in normal_form_coefficients().values():
        assert f"$$\n{sp.latex(e)}\n$$" in page
    for types in SMOOTH_CODIM2.values():  # every type the solver reports has its row
        assert all(f"`{t}`" in page for t in types), types
    from gearsym.numeric.maps.curves_grazing import MARGIN_CODIM2

    assert all(f"| `{t}` |" in page for t in MARGIN_CODIM2), MARGIN_CODIM2
    assert "::: gearsym.numeric.maps.curves\n" in page


def test_every_table_row_of_a_generated_page_belongs_to_a_table():
    """A Markdown table ends at its first blank line; a row after one renders as a paragraph of
    pipes.  In every generated page each block of '|' lines starts with a header row and its
    '| --- |' separator, and every row has the header's number of cells."""
    bad = []
    for name, page in generate.pages().items():
        lines = page.split("\n")
        for i, line in enumerate(lines):
            if not line.startswith("|") or (i and lines[i - 1].startswith("|")):
                continue
            block = [lines[j] for j in range(i, len(lines)) if all(x.startswith("|") for x in lines[i:j + 1])]
            sep = block[1].strip().strip("|").split("|") if len(block) > 1 else [""]
            if not all(re.fullmatch(r"\s*:?-{3,}:?\s*", cell) for cell in sep):
                bad.append(f"{name} line {i + 1}: {line[:60]!r} starts a block without a header separator")
                continue
            cells = block[0].count("|")
            bad += [f"{name}: row {row[:50]!r} has {row.count('|')} pipes, header {cells}"
                    for row in block if row.count("|") - row.count("\\|") != cells]
    assert not bad, "\n".join(bad)


def test_display_equations_of_a_generated_page_are_separate_blocks():
    """A ``$$`` block that closes on the line before another opens runs together with it on the
    page (one equation with a literal ``$$$$`` inside): in every generated page a closing ``$$``
    line is never followed directly by an opening one."""
    bad = []
    for name, page in generate.pages().items():
        lines = page.split("\n")
        inside = False
        for i, line in enumerate(lines):
            if line.strip() != "$$":
                continue
            if not inside and i and lines[i - 1].strip() == "$$":
                bad.append(f"{name} line {i + 1}: a $$ block opens right after one closed")
            inside = not inside
    assert not bad, "\n".join(bad)
