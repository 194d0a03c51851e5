"""The generated pages of the documentation site (no mkdocs import: tests call these functions).

Nothing here types a formula, an option or a number: each page is produced from the code.

* :func:`cli_reference` walks ``gearsym.cli.build_parser()`` (every command, nested ones too,
  every option of every argument group, its value, default and help);
* :func:`model_keys` prints ``gearsym.model.toml.SCHEMA`` (every model-file key);
* :func:`model_page` adds the equations of each shipped ``gearsym/examples/*.toml``, derived by
  :func:`gearsym.symbolic.regions.symbolic_model` and printed with ``sympy.latex``;
* :func:`theory_page` converts :func:`gearsym.symbolic.derivation.build_derivation` (the same
  sections and SymPy objects as ``derivations/gear_pair.tex``) to Markdown with MathJax maths;
* :func:`gallery_page` lists ``reports/figures/*.png`` with the command that made each one (the
  command line of ``reports/REPORT.md`` and the commands its claims cite for that figure);
* :func:`home_page` takes its opening from ``README.md``; the hand-written pages
  (``getting-started.md`` with the tutorial, ``command-line.md``, ``architecture.md``) get their
  ``<!-- gearsym:NAME -->`` markers filled by :func:`expand_markers` (the README's exit statuses,
  the package layout), so each text lives in one place;
* :func:`api_pages` writes one mkdocstrings page per package of gearsym, the public face
  (:mod:`gearsym.face`, ``import gearsym as gs``) first.

:func:`pages` returns them all as ``{docs path: Markdown}``; :func:`write_all` writes them to a
folder.  ``docs/hooks.py`` hands them to mkdocs at build time.
"""

from __future__ import annotations

import argparse
import copy
import importlib
import inspect
import math
import pkgutil
import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REPORTS = ROOT / "reports"
EXAMPLES = ROOT / "gearsym" / "examples"

#: The columns of a ``SCHEMA`` row, in order (a longer row gets its extra columns numbered).
SCHEMA_COLUMNS = ("key", "form", "type", "default", "meaning")


# ------------------------------------------------------------------------------------ helpers


def _cell(text: object) -> str:
    """Text for one Markdown table cell: pipes escaped, newlines flattened."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def _code(text: object) -> str:
    """Inline code that may itself contain backticks."""
    s = str(text)
    fence = "``" if "`" in s else "`"
    pad = " " if s.startswith("`") or s.endswith("`") else ""
    return f"{fence}{pad}{s}{pad}{fence}"


def slug(text: str) -> str:
    """The anchor Python-Markdown's toc extension gives a heading (its default slugify)."""
    from markdown.extensions.toc import slugify

    return slugify(text, "-")


def readme_section(title_prefix: str, text: str | None = None) -> str:
    """The README's ``## <title_prefix>...`` section, without its heading line, up to the next ``## ``."""
    text = (ROOT / "README.md").read_text() if text is None else text
    lines = text.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("## " + title_prefix))
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
    return "\n".join(lines[start + 1:end]).strip("\n") + "\n"


# ------------------------------------------------------------------------------------ the CLI


def _subcommands(parser: argparse.ArgumentParser):
    """(name, one-line help, sub-parser) of every sub-command of ``parser`` (aliases once)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {c.dest: c.help for c in action._choices_actions}
            seen: set[int] = set()
            for name, sub in action.choices.items():
                if id(sub) in seen:
                    continue
                seen.add(id(sub))
                yield name, helps.get(name), sub


def walk_commands(parser: argparse.ArgumentParser, prefix: tuple[str, ...] | None = None, help_=None):
    """Every command below ``parser``, depth first: (words of the command line, help, parser).

    Nested sub-commands (``gearsym a b``) are walked too, so any command registered later is in.
    """
    prefix = (parser.prog.split()[0],) if prefix is None else prefix
    subs = list(_subcommands(parser))
    if len(prefix) > 1:
        yield prefix, help_, parser
    for name, h, sub in subs:
        yield from walk_commands(sub, prefix + (name,), h)


def _type_text(action: argparse.Action) -> str:
    """What the option's value must be: its choices, or the first line of its type's docstring."""
    if action.choices is not None and not isinstance(action, argparse._SubParsersAction):
        return "one of " + ", ".join(_code(c) for c in action.choices)
    t = action.type
    if t is None:
        return ""
    doc = inspect.getdoc(t) if inspect.isfunction(t) else None
    if doc:
        first = doc.splitlines()[0].removeprefix("argparse type:").strip().rstrip(".")
        return first
    return getattr(t, "__name__", str(t))


def _value_text(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    if action.nargs == 0:
        return "(flag)"
    fmt = parser._get_formatter()
    default_metavar = action.dest.upper() if action.option_strings else action.dest
    if action.choices is not None and action.metavar is None:  # the type column lists the choices
        action = copy.copy(action)
        action.metavar = default_metavar
    return fmt._format_args(action, default_metavar)


def _default_text(action: argparse.Action) -> str:
    if isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
        return "–"
    d = action.default
    if d is argparse.SUPPRESS or d is None:
        return "required" if action.required else "–"
    if isinstance(action, argparse._StoreTrueAction):
        return "off" if d is False else "on"
    if isinstance(action, argparse._StoreFalseAction):
        return "on" if d is True else "off"
    if isinstance(d, (list, tuple)):
        return _code(" ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in d))
    if isinstance(d, float):
        return _code(f"{d:g}")
    return _code(d)


def _help_text(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    if action.help is None:
        return ""
    if action.help is argparse.SUPPRESS:
        return "(not listed by --help)"
    return parser._get_formatter()._expand_help(action)


def _option_rows(parser: argparse.ArgumentParser):
    """(group title, [row, ...]) per argument group; a row lists option, value, type, default, help."""
    for group in parser._action_groups:
        rows = []
        for a in group._group_actions:
            if isinstance(a, argparse._SubParsersAction):
                continue
            names = ", ".join(_code(o) for o in a.option_strings) or _code(a.metavar or a.dest)
            rows.append((names, _code(_value_text(parser, a)) if a.nargs != 0 else "(flag)",
                         _type_text(a), _default_text(a), _help_text(parser, a)))
        if rows:
            yield group.title, rows


def command_anchor(words: tuple[str, ...]) -> str:
    """The anchor of a command's section on the CLI page (``gearsym-orbit``)."""
    return "-".join(words)


def cli_reference(parser: argparse.ArgumentParser | None = None) -> str:
    """The CLI reference page: every command of ``parser`` (default ``gearsym.cli.build_parser()``)."""
    if parser is None:
        from gearsym.cli import build_parser

        parser = build_parser()
    commands = list(walk_commands(parser))
    out = ["# Command-line reference", "",
           "Generated from the argparse parsers of `gearsym.cli` (`gearsym.cli.build_parser()`) when "
           "the site is built: every command, every option, its default and its help text, as "
           "`gearsym COMMAND --help` prints them.", "",
           "Bad input (a value outside what the table allows, an unknown option or config key) is one "
           "line on stderr naming it, and exit status 2.", "",
           "| command | what it does |", "| --- | --- |"]
    for words, h, _ in commands:
        out.append(f"| [{_code(' '.join(words))}](#{command_anchor(words)}) | {_cell(h or '')} |")
    out += ["", f"## Options of `{parser.prog}` itself", "",
            "| option | what it is |", "| --- | --- |"]
    for title, rows in _option_rows(parser):
        for names, _, _, _, h in rows:
            out.append(f"| {names} | {_cell(h)} |")
    out.append("")
    for words, h, sub in commands:
        out += [f"## {' '.join(words)} {{#{command_anchor(words)}}}", ""]
        if h:
            out += [h[0].upper() + h[1:] + ("" if h.endswith(".") else "."), ""]
        if sub.description:
            out += [sub.description.strip(), ""]
        usage = sub.format_usage().strip()
        out += ["```text", usage.removeprefix("usage: "), "```", ""]
        for title, rows in _option_rows(sub):
            out += [f"**{(title or 'options').capitalize()}**", "",
                    "| option | value | type | default | meaning |", "| --- | --- | --- | --- | --- |"]
            out += ["| " + " | ".join(_cell(c) if i else c for i, c in enumerate(row)) + " |" for row in rows]
            out.append("")
        if sub.epilog:
            out += [sub.epilog.strip(), ""]
    return "\n".join(out)


# ------------------------------------------------------------------------------------ model files


def model_keys(schema=None) -> str:
    """The table of every model-file key, one row per entry of ``gearsym.model.toml.SCHEMA``."""
    if schema is None:
        from gearsym.model.toml import SCHEMA as schema
    width = max(len(r) for r in schema)
    cols = list(SCHEMA_COLUMNS[:width]) + [f"column {i + 1}" for i in range(len(SCHEMA_COLUMNS), width)]
    out = ["| " + " | ".join(cols) + " |", "|" + " --- |" * len(cols)]
    for row in schema:
        cells = [_code(row[0])] + [_cell(c) for c in row[1:]] + [""] * (width - len(row))
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def _displays(exprs) -> list[str]:
    """Display-math blocks of SymPy objects, each followed by a blank line: two ``$$`` blocks on
    consecutive lines run together into one on the page (a literal ``$$$$`` between them)."""
    out: list[str] = []
    for e in exprs:
        out += [f"$$\n{_tex(e)}\n$$", ""]
    return out


def _tex(obj) -> str:
    import sympy as sp

    return sp.latex(obj)


def _interval(lo, hi):
    import sympy as sp

    def conv(v, inf):
        if isinstance(v, (int, float)) and math.isinf(v):
            return inf
        return sp.nsimplify(v) if isinstance(v, (int, float)) else v

    return sp.Interval.open(conv(lo, -sp.oo), conv(hi, sp.oo))


def model_equations(model) -> str:
    """The equations of a :class:`gearsym.model.Model`, derived by ``symbolic_model`` (LaTeX)."""
    import sympy as sp

    from gearsym.symbolic.regions import symbolic_model, subset_symbol, region_symbol
    from gearsym.symbolic.liouville import liouville, saltation_matrix

    st = model.structure
    if st.n > 1:
        return _model_equations_nd(model)
    sm = symbolic_model(st)
    lv = liouville(st)
    x = sm.x
    out = []
    out += ["Mesh stiffness and forcing:", "",
            "$$", "k(t) = " + _tex(sm.stiffness) + r",\qquad q(t) = " + _tex(sm.forcing), "$$", ""]
    out += ["| region | " + _tex_inline(x[0]) + " in | $\\operatorname{tr} A_r$ |", "| --- | --- | --- |"]
    for i, r in enumerate(sm.regions):
        out.append(f"| ${_tex(region_symbol(r.name))}$ | ${_tex(_interval(r.lower, r.upper))}$ | "
                   f"${_tex(lv.trace[i])}$ |")
    out += ["", "The field in each region:", ""]
    for r in sm.regions:
        out += ["$$", f"F^{{({_tex(region_symbol(r.name))})}}(t, x) = " + _tex(r.field), "$$", ""]
    out += ["| subset | crossing | saltation matrix $S$ | $\\det S$ |", "| --- | --- | --- | --- |"]
    for s in sm.subsets:
        S = saltation_matrix(st, s.name)
        rel = sp.StrictGreaterThan(x[1], 0) if s.sign_v > 0 else sp.StrictLessThan(x[1], 0)
        out.append(f"| ${_tex(subset_symbol(s.name))}$ | ${_tex(sp.Eq(x[0], s.u, evaluate=False))}$, "
                   f"${_tex(rel)}$: ${_tex(region_symbol(s.source))} \\to {_tex(region_symbol(s.target))}$ | "
                   f"${_cell(_tex(S))}$ | ${_tex(lv.det_s[s.code])}$ |")
    out.append("")
    return "\n".join(out)


def _model_equations_nd(model) -> str:
    """An n-coordinate model: M, C, K, load and forcing, the elements, and per element crossing its
    saltation matrix (from :func:`gearsym.symbolic.nd.crossings`); the 3^E region fields are the
    products of the elements' branches, printed in the derivation (``gearsym derive --config``)."""
    import sympy as sp

    from gearsym.symbolic.regions import symbolic_model
    from gearsym.symbolic.liouville import liouville
    from gearsym.symbolic.nd import crossings

    st = model.structure
    sm = symbolic_model(st)
    lv = liouville(st)
    q = sp.Matrix([sp.Symbol(c) for c in st.coordinates])
    t = sm.t
    force = sp.Matrix([st.load[i] + sum((f.amplitude[i] * sp.cos(f.order * st.omega * t + f.phase)
                                         for f in st.forcing), sp.Integer(0)) for i in range(st.n)])
    out = [f"Coordinates $q = {_tex(q.T)}^T$, state $x = (q, q')$; "
           r"$M q'' + C q' + K q + \sum_e l_e F_e = f(t)$ with", "",
           "$$", rf"M = {_tex(sp.Matrix(st.mass))},\quad C = {_tex(sp.Matrix(st.damping))},\quad "
           rf"K = {_tex(sp.Matrix(st.stiffness))},\quad f(t) = {_tex(force)}", "$$", "",
           "| element | $l_e$ | gap $[-b^-, b^+]$ | $k_e(t)$ | damping |", "| --- | --- | --- | --- | --- |"]
    for e in st.elements:
        out.append(f"| `{e.name}` | ${_tex(sp.Matrix(e.direction).T)}$ | "
                   f"$[{_tex(-e.gap_back)}, {_tex(e.gap_drive)}]$ | ${_tex(e.stiffness_expr(st.omega, t))}$ | "
                   f"${_tex(e.damping)}$ ({e.damping_when}) |")
    traces = {}
    for tr in lv.trace:
        traces[tr] = traces.get(tr, 0) + 1
    out += ["", f"{len(sm.regions)} regions (every combination of the elements' branches "
            r"$+$, gap, $-$); $\operatorname{tr} A_r$ over them: "
            + ", ".join(f"${_tex(k)}$ ({v} regions)" for k, v in traces.items()) + ".", "",
            r"| subset | element | crossing | saltation matrix $S$ | $\det S$ |",
            "| --- | --- | --- | --- | --- |"]
    for c in crossings(st):
        out.append(f"| `{c.name}` | `{st.elements[c.element].name}` | "
                   rf"`{c.before}` $\to$ `{c.after}` at $\delta = {_tex(c.value)}$ | "
                   f"${_cell(_tex(c.S))}$ | ${_tex(c.det)}$ |")
    out.append("")
    return "\n".join(out)


def _tex_inline(obj) -> str:
    return "$" + _tex(obj) + "$"


def examples_section() -> str:
    """Every ``gearsym/examples/*.toml``: the file as shipped, its parameters and its equations."""
    from gearsym.model.toml import model_from_table

    out = []
    for path in sorted(EXAMPLES.glob("*.toml")):
        rel = path.relative_to(ROOT).as_posix()
        text = path.read_text()
        out += [f"### {rel}", "", "```toml", text.rstrip("\n"), "```", ""]
        table = tomllib.loads(text).get("model")
        if not isinstance(table, dict):
            continue
        model = model_from_table(table, where=f"{rel} [model]")
        out += [f"`gearsym orbit --config {rel}` runs it. Its parameters (in the model's order) and "
                "equations, derived from the file by `gearsym.symbolic.regions.symbolic_model`:", "",
                "| parameter | value |", "| --- | --- |"]
        out += [f"| `{k}` | {v:.12g} |" for k, v in model.as_dict().items()]
        out += ["", model_equations(model)]
    return "\n".join(out)


def _module_doc(name: str, heading_level: int = 3) -> str:
    """A mkdocstrings block showing only a module's docstring."""
    return (f"::: {name}\n    options:\n      members: false\n      show_root_heading: true\n"
            f"      heading_level: {heading_level}\n")


def model_page() -> str:
    """The model: its class and equations, every model-file key, the shipped examples rendered."""
    from gearsym.model import paper_model

    return "\n".join([
        "# The model", "",
        "The paper's equation (He et al. 2018, eq. (7)-(8)) is one member of a class of clearance-type "
        "gear models. A model is data (`gearsym.model.Model`: a SymPy structure plus parameter values); "
        "every command takes one through `--config FILE.toml` with a `[model]` table, and no string "
        "in it is ever evaluated.", "",
        "## The paper's model", "",
        "Derived from `gearsym.model.paper_model()` by `symbolic_model` and printed with `sympy.latex` "
        "when this page is built. $x_1 = u$, $x_2 = \\dot u$; the field in region $D_r$ is "
        "$\\dot x = F^{(r)}(t, x)$, its Jacobian $A_r$.", "",
        model_equations(paper_model()),
        "## The class of models", "",
        _module_doc("gearsym.model.spec"),
        "## Model-file keys", "",
        "Every key of the `[model]` table, with its meaning, type, default and allowed range: generated "
        "from `gearsym.model.toml.SCHEMA`, the table the parser checks its keys against. A misspelt or "
        "unknown key, a value outside its range, a stiffness that reaches zero within the period are "
        "one line naming it and exit status 2. Keys outside `[model]` are the commands' option names "
        "([CLI reference](cli.md)).", "",
        model_keys(),
        "## Shipped examples", "",
        examples_section(),
    ])


# ------------------------------------------------------------------------------------ theory

_TEXT_SUBS = (
    (r"\\subsection\*\{(.*)\}", r"\1"),
    (r"\\label\{[^}]*\}", ""),
    (r"\\textbf\{([^{}]*)\}", r"**\1**"),
    (r"\\textit\{([^{}]*)\}", r"*\1*"),
    (r"\\emph\{([^{}]*)\}", r"*\1*"),
    (r"---", "\u2014"),
    (r"--", "\u2013"),
    (r"``", "\u201c"),
    (r"''", "\u201d"),
    (r"\\ ", " "),
    (r"~", "\u00a0"),
    (r"\\%", "%"),
    (r"\\&", "&"),
    (r"\\#", "#"),
    (r"\\_", "_"),
    (r"\\\{", "{"),
    (r"\\\}", "}"),
)


def _texttt(mt: re.Match) -> str:
    s = mt.group(1)
    for a, b in (("\\textbackslash{}", "\\"), ("\\textquotesingle{}", "'"), ("\\^{}", "^"), ("\\_", "_"),
                 ("\\{", "{"), ("\\}", "}"), ("\\%", "%"), ("\\&", "&"), ("\\#", "#")):
        s = s.replace(a, b)
    return _code(s)


def latex_prose(text: str, labels: dict[str, str] | None = None, in_table: bool = False) -> str:
    """LaTeX prose of the derivation -> Markdown; ``$...$`` maths is kept for MathJax.

    ``\\ref{label}`` becomes a link to the section carrying that label; in a table cell, ``|``
    inside maths becomes ``\\vert``.
    """
    labels = labels or {}
    parts = re.split(r"(\$[^$]*\$)", text)
    out = []
    for i, part in enumerate(parts):
        if i % 2:
            out.append(part.replace("|", "\\vert ") if in_table else part)
            continue
        part = re.sub(r"\\texttt\{((?:[^{}]|\{\})*)\}", _texttt, part)
        part = re.sub(r"Section~\\ref\{([^}]*)\}",
                      lambda mt: f"[{labels.get(mt.group(1), ('', mt.group(1)))[1]}](#{labels.get(mt.group(1), (mt.group(1),))[0]})",
                      part)
        for pat, rep in _TEXT_SUBS:
            part = re.sub(pat, rep, part)
        out.append(part)
    return "".join(out)


_GREEK = {"alpha": "α", "beta": "β", "delta": "δ", "lambda": "λ", "omega": "ω", "phi": "φ",
          "psi": "ψ", "theta": "θ", "xi": "ξ", "pm": "±", "partial": "∂", "to": "→"}


def toc_label(latex_text: str) -> str:
    """Plain text of a heading with maths, for the table of contents (which MathJax does not typeset)."""
    def plain(mt: re.Match) -> str:
        s = re.sub(r"\\(left|right)\b", "", mt.group(1)).replace("''", "″").replace("'", "′")
        s = re.sub(r"\\([A-Za-z]+)", lambda m: _GREEK.get(m.group(1), m.group(1)), s)
        return re.sub(r"[{}\s]", "", s)

    text = re.sub(r"\$([^$]*)\$", plain, latex_text)
    return latex_prose(text).replace('"', "'")


def _display_md(latex: str) -> str:
    """A LaTeX display block (``equation*``/``align*``) as a MathJax ``$$`` block."""
    s = latex.strip()
    s = re.sub(r"^\\begin\{equation\*\}\s*|\s*\\end\{equation\*\}$", "", s)
    s = s.replace("\\begin{align*}", "\\begin{aligned}").replace("\\end{align*}", "\\end{aligned}")
    return "$$\n" + s + "\n$$"


def _split_cells(row: str) -> list[str]:
    """Cells of a tabular row split at ``&`` outside ``$...$``."""
    cells, cur, inmath = [], "", False
    for ch in row:
        if ch == "$":
            inmath = not inmath
        if ch == "&" and not inmath:
            cells.append(cur.strip())
            cur = ""
            continue
        cur += ch
    cells.append(cur.strip())
    return cells


def _tabular_md(latex: str, labels) -> str:
    """A booktabs ``tabular`` (as the derivation writes it) -> a Markdown table."""
    lines = [ln.strip() for ln in latex.splitlines()]
    body = lines[lines.index(r"\toprule") + 1:lines.index(r"\bottomrule")]
    mid = body.index(r"\midrule")
    rows = [_split_cells(ln.removesuffix(r"\\").strip()) for ln in body if ln != r"\midrule"]
    header, rows = rows[:mid][0], rows[mid:]
    fmt = lambda cells: "| " + " | ".join(latex_prose(c, labels, in_table=True) for c in cells) + " |"  # noqa: E731
    return "\n".join([fmt(header), "|" + " --- |" * len(header)] + [fmt(r) for r in rows])


def _block_md(obj, labels) -> str:
    from gearsym.symbolic.document import display

    if isinstance(obj, str):  # a _Raw block: a display, a table or prose
        s = obj.strip()
        if s.startswith(r"\begin{center}") and r"\begin{tabular}" in s:
            return _tabular_md(s, labels)
        if s.startswith(r"\begin{equation*}") or s.startswith(r"\begin{align*}"):
            return _display_md(s)
        m = re.fullmatch(r"\\checkline\{(.*)\}", s, flags=re.S)
        if m:
            return '!!! note "Check"\n    ' + latex_prose(m.group(1), labels)
        return latex_prose(s, labels)
    return _display_md(display(obj))


def derivation_markdown(doc=None, heading: str = "##") -> str:
    """The derivation (default :func:`~gearsym.symbolic.derivation.build_derivation`) as Markdown."""
    if doc is None:
        from gearsym.symbolic.derivation import build_derivation

        doc = build_derivation()
    labels = {}
    for sec in doc.sections:
        for lab in re.findall(r"\\label\{([^}]*)\}", sec.title):
            title = latex_prose(sec.title)
            labels[lab] = (slug(title), title)
    out = []
    for i, sec in enumerate(doc.sections):
        out += [f"{heading} {latex_prose(sec.title, labels)}", ""]
        if sec.intro:
            out += [latex_prose(sec.intro, labels), ""]
        for st in sec.steps:
            if st.claim.startswith("\\subsection*{"):
                title = st.claim[len("\\subsection*{"):].removesuffix("}")
                out += [f"{heading}# {latex_prose(title, labels)} {{ data-toc-label=\"{toc_label(title)}\" }}", ""]
            elif st.claim:
                out += [latex_prose(st.claim, labels), ""]
            for obj in st.math:
                out += [_block_md(obj, labels), ""]
            if st.check is not None:
                kind, word = ("success", "passed") if st.check[0] else ("failure", "FAILED")
                out += [f'!!! {kind} "Check {word}"', "    " + latex_prose(st.check[1], labels), ""]
        for block in doc.raw_blocks.get(i, []):
            out += [_block_md(block, labels), ""]
    return "\n".join(out)


def invariants_markdown() -> str:
    """tr A_r and det S of every shipped example, from :func:`gearsym.symbolic.liouville.liouville`."""
    from gearsym.model import paper_model
    from gearsym.symbolic.regions import region_symbol, subset_symbol, symbolic_model
    from gearsym.symbolic.liouville import liouville
    from gearsym.model.toml import model_from_table

    models = [("`gearsym.model.paper_model()`", paper_model())]
    for path in sorted(EXAMPLES.glob("*.toml")):
        table = tomllib.loads(path.read_text()).get("model")
        if isinstance(table, dict):
            models.append((f"`{path.relative_to(ROOT).as_posix()}`", model_from_table(table)))
    out = ["| model | $\\operatorname{tr} A_r$ per region | $\\det S$ per boundary subset |",
           "| --- | --- | --- |"]
    for name, model in models:
        sm = symbolic_model(model.structure)
        lv = liouville(model.structure)
        tr = ", ".join(f"${_tex(region_symbol(r.name))}$: ${_tex(lv.trace[i])}$" for i, r in enumerate(sm.regions))
        ds = ", ".join(f"${_tex(subset_symbol(s.name))}$: ${_tex(lv.det_s[s.code])}$" for s in sm.subsets)
        out.append(f"| {name} | {tr} | {ds} |")
    return "\n".join(out) + "\n"


def theory_page() -> str:
    """Theory: the generated derivation, then Floquet/Lyapunov with saltation and continuation."""
    return "\n".join([
        "# Theory", "",
        "The sections below are the derivation that `gearsym derive` writes to "
        "`derivations/gear_pair.tex`: the same `gearsym.symbolic.derivation.build_derivation()` "
        "sections, each formula printed from the SymPy object the code computed, each check the result "
        "of a computation made while this page was built. Regions, boundaries, saltation matrices, "
        "grazing and the discontinuity map near grazing, sliding, and the corrections to the paper.", "",
        derivation_markdown(),
        "## Floquet multipliers and Lyapunov exponents with saltation", "",
        "The tangent dynamics jumps by the saltation matrix at every crossing, so the determinant of the "
        "monodromy matrix is $\\det M = \\exp\\left(\\int_0^{nT} \\operatorname{tr} A_{r(t)}\\,dt\\right)"
        "\\prod_i \\det S_i$ (Liouville's formula with jumps). The two factors, derived for each model by "
        "`gearsym.symbolic.liouville.liouville`:", "",
        invariants_markdown(),
        _module_doc("gearsym.symbolic.liouville"),
        _module_doc("gearsym.numeric.maps.orbits"),
        _module_doc("gearsym.numeric.maps.lyapunov"),
        "## Continuation and its events", "",
        _module_doc("gearsym.numeric.maps.continuation"),
        "## The discontinuity map, checked numerically", "",
        _module_doc("gearsym.verification.discontinuity"),
    ])


def curves_page() -> str:
    """Curves of codimension-one points in two parameters: the defining systems and the k1 = 0
    grazing curve printed from :mod:`gearsym.symbolic.curves`, the solver's own description, and
    what each codimension-two point means for a gear pair."""
    from gearsym.numeric.maps.curves_grazing import MARGIN_FLOOR, RESONANT_TOL
    from gearsym.symbolic.curves import defining_systems, linear_grazing_curve, normal_form_coefficients

    systems = defining_systems()
    names = {"pd": "Period doubling (`--kind pd`)", "fold": "Fold, the saddle-node of periodic orbits "
             "(`--kind fold`)", "ns": "Neimark-Sacker (`--kind ns`, two or more coordinates)",
             "grazing": "Grazing (`--kind grazing`), one coordinate",
             "grazing-n": "Grazing (`--kind grazing`), n coordinates"}
    out = ["# Curves in two parameters", "",
           "`gearsym curve` (Python: `gs.continue_curve`) follows a curve of period-doubling, fold, Neimark-Sacker or grazing "
           "points of period-k orbits in two model parameters P and Q, by pseudo-arclength continuation "
           "of a defining system: one equation fewer than unknowns, so its solutions form a curve. Each "
           "system below is printed from the SymPy objects of `gearsym.symbolic.curves.defining_systems()`.", ""]
    for kind, (eqs, unknowns) in systems.items():
        out += [f"## {names[kind]}", "", f"Unknowns ${_tex(unknowns)}$:", ""]
        out += _displays(eqs)
    out += ["Here M is the monodromy matrix of the period-k orbit (with the saltation matrix at every "
            "crossing), b and c the singular vectors of the smallest singular value of A at the last "
            "accepted point; g, the test function, is zero exactly where A is singular: a multiplier at "
            "-1 (period doubling) or +1 (fold), or for Neimark-Sacker a product of two multipliers equal "
            "to 1 (M^[2] is the second compound matrix of M, whose eigenvalues are those products): a "
            "complex pair on the unit circle, whose angle theta each point reports. For grazing, the state is taken on the section "
            "omega t = theta, so the grazing time t* is an unknown of the system and the orbit touches the "
            "boundary there with zero velocity. With n coordinates the grazed quantity is the element's "
            "deflection, the dot product of its direction l_e (from the model) with the coordinates, and b is "
            "the boundary of the chosen side: the gap's drive value b+ or minus its back value b-; `--element` "
            "and `--side` choose it (by default the boundary the first one-parameter grazing event comes nearest).", "",
            "## A check with a closed form", "",
            "With k1 = 0 the permanent-contact orbit of the paper's form is linear; its minimum reaches the "
            "boundary where f_av equals (derived by `gearsym.symbolic.curves.linear_grazing_curve()` from "
            "the field of the contact region)", "",
            f"$$\nf_{{av}} = {_tex(linear_grazing_curve())}\n$$", "",
            "and the continued grazing curve matches it to 1e-8 (`tests/numeric/test_curves.py`).", "",
            "## Codimension-two points", "",
            "| type | where | what it means for a gear pair |", "| --- | --- | --- |",
            "| `grazing-pd` | a PD curve meets a grazing curve | the tooth contact starts or stops touching "
            "a flank exactly as the orbit doubles its period: on one side the period doubling is smooth, "
            "on the other the doubled orbit impacts (the map has its 3/2-power term) |",
            "| `grazing-fold` | a fold curve meets a grazing curve | the jump of the frequency response "
            "(the fold) coincides with contact loss or impact onset: the hysteresis band's edge changes "
            "its mechanism there |",
            "| `grazing-ns` | an NS curve meets a grazing curve | the quasi-periodic (torus) motion born at "
            "the Neimark-Sacker point starts or stops hitting a clearance (n >= 2: e.g. a bearing gap) |",
            "| `generalized-flip` | PD curve: the flip coefficient c changes sign | the period doubling "
            "turns from supercritical (a small stable doubled orbit: the rattle grows gently) to subcritical "
            "(an unstable doubled orbit: the pair jumps to a distant motion, with hysteresis) |",
            "| `fold-flip` | PD curve: det(M - I) changes sign (n >= 2) | a second multiplier at +1: the "
            "doubling coincides with a jump of the response |",
            "| `1:2` | PD curve: p.q changes sign (n >= 2), NS curve: kappa = -1 | a double multiplier -1 "
            "(a Jordan block): the torus motion locks to twice the mesh period. A semisimple double -1 (two PD "
            "curves crossing, as where two decoupled or mirror-image parts double at once: p.q keeps its sign) "
            "is not reported: it is not a 1:2 point, and in a generic family a double -1 is a Jordan block |",
            "| `cusp` | fold curve: the fold coefficient a changes sign | two folds of the frequency response "
            "meet: the hysteresis band closes (beyond it the response is single-valued) |",
            "| `fold-flip` | fold curve: det(M + I) changes sign | the jump coincides with a doubling |",
            "| `1:1`, `1:3`, `1:4` | NS curve: kappa = 1, -1/2, 0 | strong resonances: the torus motion "
            "locks to 1, 3 or 4 mesh periods |",
            "| `fold-ns`, `flip-ns` | NS curve: det(M - I), det(M + I) changes sign | a third multiplier at "
            "+1 or -1 while the pair is on the unit circle |",
            "| `grazing-pd`, `grazing-fold` | grazing curve: det(M + I), det(M - I) changes sign | as above, "
            "found from the grazing side |",
            "| `double-grazing` | grazing curve: the margin of a second boundary changes sign | two clearances "
            "(or both sides of one gap) start to be hit at the same speed and load: e.g. the mesh loses contact "
            "exactly as a bearing starts to rattle; beyond it the orbit crosses both |",
            "| `resonant-grazing` | fold curve: a margin touches zero without changing sign | the jump of the "
            "frequency response just touches a contact boundary: the fold curve is tangent to the grazing curve |", "",
            "A margin, stored in a grazing or fold curve point's `tests` as `margin(element:side)`, is the "
            "extreme deflection of the orbit beyond or before a boundary it does not cross, minus that "
            "boundary: its extremum is interpolated through the engine's exact step-end states. A "
            "double-grazing is located by brentq in arclength on the margin and reported with both boundaries "
            f"and their grazing times (not where the margin is below {MARGIN_FLOOR:g} at both ends of the step: there the two "
            "boundaries are grazed together all along, as the bearing example's mirror-image bearings, u_g = -u_p, "
            "and the margin's sign is rounding); a resonant-grazing is the zero of the margin's derivative where the margin "
            f"is within {RESONANT_TOL:g} of zero. Checked: the double-grazing of the bearing model's two bearings at equal "
            "bearing stiffness against the linear steady state (`tests/numeric/test_curves_grazing.py`). "
            "Along a fold curve a touching zero asks the margin and its slope to vanish together: one condition "
            "more than a grazing-fold, so in a generic two-parameter family it does not occur and a third "
            "parameter has to be tuned to meet one. `gearsym curve --kind fold --element E --side S --touch R R0 R1` "
            "(Python: `gs.resonant_grazing_point`) does that: for each value R of the third parameter it follows the fold curve, locates the margin's "
            "extremum along it (as the detector does), and solves extremum(R) = 0 in a bracket of R (past the "
            "tangency the fold curve cannot be continued through the grazing, so there only the sign is known: "
            "secant steps from the near side, regula falsi once both signs have values). On the paper's model "
            "the fold curve in (omega, f_av) of the orbit that loses contact on the drive side has a minimum of "
            "its back-side margin, which reaches zero in f_e: the fold curve touches the impact-onset grazing "
            "curve, and `gearsym curve --kind fold` at that f_e reports the resonant-grazing "
            "(`tests/numeric/test_curves_resonant.py`: the point against SciPy's solve_ivp -- the orbit returns, its "
            "minimum lies on the back boundary with zero velocity, and a finite-difference monodromy has a "
            "multiplier +1). Near the touching zero the orbit comes within the corrector's difference step of "
            "the boundary, where central differences of the map straddle it and stall Newton; these searches "
            "take one-sided differences on the side whose orbit visits the same regions.", "",
            "On PD, fold and NS curves the solver locates the grazing types where the orbit's crossing structure changes "
            "between two points (the zero of det(M + I), det(M - I) or det(M^[2] - I) along the grazed boundary's "
            "grazing curve, brentq in its arclength), reports them in `codim2` and continues the curve "
            "on the far side; where the corrector cannot pass the grazing (the curve has a corner there) it "
            "solves for the point directly, reports it with `\"continued\": false` and ends the curve. "
            "The smooth types are zeros of test functions of the curve point, located by brentq in "
            "arclength (each trial a corrector solve), as the one-parameter continuation locates its "
            "events. The normal-form coefficients (printed from `gearsym.symbolic.curves.normal_form_coefficients()`; "
            "q, p the right and left null vectors of M + I, resp. M - I, with p.q = 1; B, C the second and "
            "third derivatives of the period-k map, here central differences of the exact Poincare map):", "",
            *_displays(normal_form_coefficients().values()),
            "kappa is taken over the pair whose product is nearest 1: cos theta on the unit circle. Where "
            "the pair passes theta = 0 or pi without leaving the circle (kappa touches 1 or -1) the 1:1 / "
            "1:2 point is the zero of d kappa / ds. Checked (`tests/numeric/test_curves.py`, each against a computation "
            "that shares no code with the solver): a generalized flip on the paper's PD curve in (k1, f_av) "
            "(c from the period-2 orbit's amplitude on both sides), a cusp on its fold curve in (f_e, f_av) "
            "(a polynomial fit of the map on a line), 1:2, 1:3, 1:4 on the NS curve of two coupled linear "
            "oscillators (the eigenvalue prediction) and grazing-pd on a grazing curve; fold-flip, the PD "
            "curve's 1:2, fold-ns and flip-ns on linear two-coordinate models whose points fsolve finds on "
            "SciPy monodromies (`tests/numeric/test_curves_codim2.py`). "
            "The grazing-ns points of the bearing example's NS curve are checked in "
            "`tests/numeric/test_curves_grazing_ns.py` (on the grazing curve and periodic by SciPy's solve_ivp, the "
            "pair on the unit circle, the same point from two steps and from the direct solve). "
            "Near a grazing the map's differences straddle the boundary and the "
            "coefficients there are not meaningful (a jump of a test function is not reported).", "",
            "## The stability chart", "",
            "`gearsym regimes ... --curves pd,fold,ns,grazing` starts a curve at each boundary of those kinds "
            "that the first locus row (the smallest value of `--param2`) located, continues it in `--param2` "
            "across the plane and draws it, with its codimension-two points marked and labelled, over the "
            "motion-class and period panels; a curve that stops short keeps its status in the legend and a note "
            "says where (`tests/numeric/test_curves.py` checks that the PD curve lies on the map's period "
            "1 / 2 boundary within the grid spacing, `tests/cli/test_curve_cli.py` that the bearing model's "
            "grazing curve lies between the cells where its gear bearing keeps and leaves its contact). `gearsym curve --over FILE` draws one curve over a saved "
            "`map2d --out` .npz or `regimes --out` .json, and `--start EVENT.json` starts it from an event "
            "saved by `gearsym continue --json`.", "",
            "## The solver", "",
            _module_doc("gearsym.numeric.maps.curves")]
    return "\n".join(out)


# ------------------------------------------------------------------------------------ gallery


def _figure_numbers(place: str) -> set[int]:
    """Figure numbers a claim's place cites: ``Fig. 7``, ``Figs. 10, 11, 13``, ``Figs. 16-18``."""
    nums: set[int] = set()
    for mt in re.finditer(r"Figs?\.\s*((?:\d+\s*(?:[-,]\s*)?)+)", place):
        for a, b in re.findall(r"(\d+)(?:\s*-\s*(\d+))?", mt.group(1)):
            nums.update(range(int(a), int(b or a) + 1))
    return nums


def report_claims(report_text: str) -> list[dict]:
    """The rows of REPORT.md's claims table: id, place, claim, command, verdict."""
    lines = report_text.splitlines()
    head = next(i for i, ln in enumerate(lines) if ln.startswith("| id | place |"))
    cols = [c.strip() for c in lines[head].strip("|").split("|")]
    rows = []
    for ln in lines[head + 2:]:
        if not ln.startswith("|"):
            break
        cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", ln.strip())[1:-1]]
        rows.append(dict(zip(cols, cells)))
    return rows


def _figure_functions() -> dict[str, tuple[str, str]]:
    """Plotting function name -> (its qualified name, the first line of its docstring)."""
    mod = importlib.import_module("gearsym.plotting.paper")
    return {n: (f"{mod.__name__}.{n}", (inspect.getdoc(f) or "").splitlines()[0])
            for n, f in vars(mod).items() if n.startswith("fig_") and inspect.isfunction(f)}


def _maker(stem: str, funcs) -> tuple[str, str] | None:
    """The plotting function that draws figure file ``stem`` (by the figure number its docstring cites)."""
    mt = re.fullmatch(r"fig(\d+)_.*", stem)
    if mt:
        num = int(mt.group(1))
        for name, (qual, doc) in funcs.items():
            if num in _figure_numbers(doc):
                return qual, doc
    tail = stem.split("_", 1)[-1]
    return funcs.get(f"fig_{tail}")


def gallery_page(reports: Path = REPORTS) -> str:
    """Every figure of ``reports/figures``, what it shows, and the commands behind it."""
    report = (reports / "REPORT.md").read_text() if (reports / "REPORT.md").exists() else ""
    made_by = re.search(r"Generated by `([^`]*)`", report)
    made_by = made_by.group(1) if made_by else "gearsym reproduce"
    claims = report_claims(report) if report else []
    funcs = _figure_functions()
    out = ["# Gallery", "",
           f"Every figure of `reports/figures/`, as `{made_by}` wrote it (PNG shown, PDF beside it). Under "
           "each: the function that draws it, and the claims of the [reproduction report](reproduction.md) "
           "that cite the figure with the command that recomputes their numbers (taken from the report).", ""]
    listed = re.findall(r"^- `figures/([^`]+\.png)`", report, flags=re.M)  # the order reproduce wrote them
    pngs = [reports / "figures" / n for n in listed if (reports / "figures" / n).exists()]
    pngs += [p for p in sorted((reports / "figures").glob("*.png")) if p not in pngs]
    for png in pngs:
        stem = png.stem
        maker = _maker(stem, funcs)
        out += [f"## {stem}", "", f"![{stem}](figures/{png.name})", ""]
        if maker:
            out += [f"{maker[1]}", "", f"Drawn by `{maker[0]}`."]
        pdf = png.with_suffix(".pdf")
        out += ["", f"Made by `{made_by}`" + (f" (also as `reports/figures/{pdf.name}`)" if pdf.exists() else "")
                + ".", ""]
        mt = re.fullmatch(r"fig(\d+)_.*", stem)
        cited = [c for c in claims if mt and int(mt.group(1)) in _figure_numbers(c.get("place", ""))]
        if cited:
            out += ["| claim | verdict | command |", "| --- | --- | --- |"]
            for c in cited:
                out.append(f"| {c['id']}: {_cell(c.get('claim', ''))} | {_cell(c.get('verdict', ''))} | "
                           f"{_cell(c.get('command', ''))} |")
            out.append("")
    return "\n".join(out)


def _escape_cell_pipes(text: str) -> str:
    """In Markdown table rows, escape the ``|`` that are not column separators (``|x - y|``).

    A separator has a space (or the line's end) on both sides; any other ``|`` is part of a cell.
    """
    out = []
    for line in text.splitlines():
        if line.startswith("|") and not re.fullmatch(r"[|:\-\s]+", line):
            chars = list(line)
            for i, ch in enumerate(chars):
                if ch != "|" or (i and chars[i - 1] == "\\"):
                    continue
                before = i == 0 or chars[i - 1] == " "
                after = i == len(chars) - 1 or chars[i + 1] == " "
                if not (before and after):
                    chars[i] = "\\|"
            line = "".join(chars)
        out.append(line)
    return "\n".join(out) + "\n"


def included(name: str, reports: Path = REPORTS) -> str:
    """``reports/<name>`` as a page (the file as committed; stray ``|`` in cells escaped)."""
    path = reports / name
    if not path.exists():
        return f"# {name}\n\n`reports/{name}` is not there: run the command that writes it.\n"
    return _escape_cell_pipes(path.read_text())


# ------------------------------------------------------------------------------------ front pages


def home_page() -> str:
    """Home: the README's opening (what gearsym is) and a map of the site."""
    text = (ROOT / "README.md").read_text()
    intro = text.split("\n## ", 1)[0].split("\n", 1)[1].strip()
    return "\n".join([
        "# gearsym", "", intro, "",
        "| page | what it holds |", "| --- | --- |",
        "| [Getting started](getting-started.md) | install, the two quick-start commands, the model files, the tutorial |",
        "| [Using the command line](command-line.md) | the commands at a glance, the contract they follow, exit statuses, long runs |",
        "| [The model](model.md) | the equations, every model-file key, the shipped examples |",
        "| [Theory](theory.md) | the SymPy derivation: regions, saltation, grazing, sliding, Floquet, continuation |",
        "| [CLI reference](cli.md) | every command and option |",
        "| [API reference](api/index.md) | every module, from its docstrings |",
        "| [Gallery](gallery.md) | every figure of `reports/` with its command; the [reproduction report](reproduction.md); [benchmarks](benchmarks.md) |",
        "| [Architecture](architecture.md) | the data flow and the package layout |",
        "", "## How to cite", "", readme_section("How to cite", text),
    ])


def markers() -> dict:
    """The blocks a hand-written page may include as ``<!-- gearsym:NAME -->``: NAME -> function."""
    return {"package-layout": package_layout,
            "exit-status": lambda: readme_section("Exit status"),
            "physical-inputs": physical_inputs}


def physical_inputs() -> str:
    """The physical inputs of a ``[gear]`` model (``gearsym.physical.scaling.INPUTS``) and the
    dimensionless parameter each one is, with the dimension pint checks."""
    from gearsym.physical.scaling import ALIASES, INPUTS
    from gearsym.physical.units import GEAR_KEYS

    out = ["| `--param` | is the parameter | dimension checked | printed in | meaning |",
           "| --- | --- | --- | --- | --- |"]
    for name, (param, key, unit) in INPUTS.items():
        also = [a for a, n in ALIASES.items() if n == name]
        names = ", ".join(_code(n) for n in (name, *also))
        out.append(f"| {names} | {_code(param)} | {_cell(_code(GEAR_KEYS[key][0]))} | {_code(unit)} | "
                   f"{_cell(GEAR_KEYS[key][1])} |")
    return "\n".join(out) + "\n"


def expand_markers(markdown: str) -> str:
    """Replace every ``<!-- gearsym:NAME -->`` of a hand-written page by its block (:func:`markers`)."""
    blocks = markers()
    return re.sub(r"<!-- gearsym:([a-z-]+) -->", lambda m: blocks[m.group(1)](), markdown)


def package_layout() -> str:
    """Every module of gearsym with the first line of its docstring (for the architecture page)."""
    import gearsym

    out = ["| module | what it is |", "| --- | --- |"]
    names = ["gearsym"] + sorted(m.name for m in pkgutil.walk_packages(gearsym.__path__, prefix="gearsym.")
                                 if not m.name.endswith("__main__"))  # importing __main__ would run the CLI
    for name in names:
        doc = (importlib.import_module(name).__doc__ or "").strip().splitlines()
        out.append(f"| [`{name}`](api/{_api_page_of(name)}.md#{name}) | {_cell(doc[0] if doc else '')} |")
    return "\n".join(out) + "\n"


# ------------------------------------------------------------------------------------ API

_ROLE = re.compile(r":(?:func|class|mod|meth|attr|data|exc|obj|ref|py:\w+):`(~?)([^`]+)`")


def _role(m: re.Match) -> str:
    target = m.group(2)
    return f"`{target.rsplit('.', 1)[-1] if m.group(1) else target}`"


def markdown_docstring(text: str) -> str:
    """The Markdown form of one docstring, for mkdocstrings (used by ``docs/griffe_gearsym.py``).

    Doctest runs become fenced ``pycon`` blocks, or start an ``Examples`` section inside a numpy
    section; Sphinx roles become inline code; a paragraph ending in ``::`` ends in ``:``.
    """
    text = _ROLE.sub(_role, text)
    lines = text.split("\n")
    out: list[str] = []
    section = None  # the numpy section the line is in (None before the first)
    i = 0
    while i < len(lines):
        ln = lines[i]
        if i + 1 < len(lines) and ln.strip() and re.fullmatch(r"\s*-{3,}\s*", lines[i + 1]):
            section = ln.strip().lower()
            if section == "example":  # griffe's numpy parser knows the plural only
                ln, lines[i + 1] = ln.replace("Example", "Examples"), lines[i + 1] + "-"
                section = "examples"
        if ln.lstrip().startswith(">>>") and section is not None:
            if section != "examples":  # griffe reads doctests in an Examples section
                indent = ln[: len(ln) - len(ln.lstrip())]
                out += ["", indent + "Examples", indent + "--------"]
                section = "examples"
            out.append(ln)
            i += 1
            continue
        if ln.lstrip().startswith(">>>"):
            indent = ln[: len(ln) - len(ln.lstrip())]
            block = []
            while i < len(lines) and lines[i].strip() and lines[i].startswith(indent):
                block.append(lines[i][len(indent):])
                i += 1
            if out and out[-1].strip():
                out.append("")
            out += [indent + "```pycon", *(indent + b for b in block), indent + "```"]
            continue
        if ln.rstrip().endswith("::") and not ln.strip() == "::":
            ln = ln.rstrip()[:-1]
        out.append(ln)
        i += 1
    return "\n".join(out)




def api_packages() -> dict[str, list[str]]:
    """API page name -> the modules on it: one page per subpackage, one for the top-level modules."""
    import gearsym

    pages: dict[str, list[str]] = {FACE_PAGE: [FACE], "gearsym": ["gearsym"]}
    for m in sorted(pkgutil.walk_packages(gearsym.__path__, prefix="gearsym."), key=lambda m: m.name):
        if m.name.endswith("__main__") or m.name == FACE:
            continue
        pages.setdefault(_api_page_of(m.name), []).append(m.name)
    return pages


#: The public face (``import gearsym as gs``) and its API page, the first one.
FACE, FACE_PAGE = "gearsym.face", "gearsym.face"


def _api_page_of(module: str) -> str:
    import gearsym

    if module == FACE:
        return FACE_PAGE
    parts = module.split(".")
    if len(parts) == 1:
        return "gearsym"
    sub = Path(gearsym.__path__[0], parts[1])
    return ".".join(parts[:2]) if sub.is_dir() else "gearsym"


def api_pages() -> dict[str, str]:
    """``api/<page>.md`` -> mkdocstrings blocks of its modules, and ``api/index.md``."""
    pages = api_packages()
    out = {}
    index = ["# API reference", "",
             "Generated by mkdocstrings from the numpy-style docstrings of every module (their "
             "examples are doctests that `tests/test_docs.py` runs).", "",
             "Start with [the public face](gearsym.face.md) (`import gearsym as gs`: `gs.load_model`, "
             "`gs.periodic_orbit`, `gs.simulate`, ...): every analysis takes a model and returns a "
             "result with `to_dict()` and `plot()`; the other pages are the layers beneath it.", "",
             "| page | modules |", "| --- | --- |"]
    for page, mods in pages.items():
        index.append(f"| [{page}]({page}.md) | " + ", ".join(f"`{m}`" for m in mods) + " |")
        body = [f"# {page}", ""]
        for mod in mods:
            opts = "      members: false\n" if mod == "gearsym" else ""
            body.append(f"::: {mod}\n    options:\n      show_root_heading: true\n{opts}")
        out[f"api/{page}.md"] = "\n".join(body)
    out["api/index.md"] = "\n".join(index) + "\n"
    return out


# ------------------------------------------------------------------------------------ all pages


GENERATORS = {
    "index.md": home_page,
    "model.md": model_page,
    "theory.md": theory_page,
    "cli.md": cli_reference,
    "curves.md": curves_page,
    "gallery.md": gallery_page,
    "reproduction.md": lambda: included("REPORT.md"),
    "benchmarks.md": lambda: included("benchmarks.md"),
}


def pages(only=None) -> dict[str, str]:
    """Every generated page (or those in ``only``): ``{path inside the docs folder: Markdown}``."""
    out = {k: f() for k, f in GENERATORS.items() if only is None or k in only}
    if only is None or any(k.startswith("api/") for k in only):
        out.update(api_pages())
    return out


def figure_files(reports: Path = REPORTS) -> dict[str, Path]:
    """The images the gallery shows: ``{docs path: file}``."""
    return {f"figures/{p.name}": p for p in sorted((reports / "figures").glob("*.png"))}


def write_all(out_dir: str | Path, only: tuple[str, ...] | None = None) -> list[Path]:
    """Write the generated pages (all, or the paths in ``only``) under ``out_dir``; returns the files."""
    out_dir = Path(out_dir)
    written = []
    for rel, text in pages(only).items():
        path = out_dir / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        written.append(path)
    return written
