"""The derivation documents' printing and layout: SymPy's LaTeX printer with dot notation, the
document as data (:class:`Derivation` of :class:`Section` s of :class:`Step` s) and its compilation
to PDF.  Shared by the one-coordinate document (:mod:`gearsym.symbolic.derivation`) and the
n-coordinate one (:mod:`gearsym.symbolic.derivation_nd`); it knows no section of either.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import sympy as sp
from sympy.printing.latex import LatexPrinter

from ..fileio import atomic_write
from . import paper as M
from . import reduction as R

# ---------------------------------------------------------------------------------------------
# Printing.

#: Functions of time printed without their argument (the state and the angles); k(t), e(t) keep it.
_DROP_ARG = {"theta_p", "theta_g", "x", "u", "x1", "x2",
             # the n-coordinate trains (gearsym.model.trains)
             "u_p", "u_g", "u_1", "u_2", "y_p", "y_g", "theta_1", "theta_2", "theta_3", "x_1", "x_2", "delta_e"}
_TIMES = (M.t, R.tau)


class GearLatexPrinter(LatexPrinter):
    """SymPy's LaTeX printer with dot notation for time derivatives of the unknown functions.

    ``Derivative(theta_p(t), t, 2)`` prints as ``\\ddot{\\theta}_{p}``; the state functions
    theta_p, theta_g, x, u, x1, x2 of time print without ``(t)``.
    """

    def _dotted(self, name: str, order: int) -> str:
        base, _, sub = name.partition("_")
        split = re.fullmatch(r"([A-Za-z]+)([0-9]+)", base)
        if split and not sub:
            base, sub = split.group(1), split.group(2)
        accent = {1: "dot", 2: "ddot"}[order]
        return self._print(sp.Symbol(f"{base}{accent}" + (f"_{sub}" if sub else "")))

    def _print_Derivative(self, expr):
        f = expr.expr
        if (
            isinstance(f, sp.core.function.AppliedUndef)
            and len(f.args) == 1
            and f.args[0] in _TIMES
            and len(expr.variable_count) == 1
            and expr.variable_count[0][0] == f.args[0]
            and expr.variable_count[0][1] in (1, 2)
        ):
            text = self._dotted(f.func.__name__, int(expr.variable_count[0][1]))
            if f.func.__name__ in _DROP_ARG:
                return text
            return text + r"{\left(%s \right)}" % self._print(f.args[0])
        return super()._print_Derivative(expr)

    def _print_Function(self, expr, exp=None):
        if (
            isinstance(expr, sp.core.function.AppliedUndef)
            and expr.func.__name__ in _DROP_ARG
            and len(expr.args) == 1
            and expr.args[0] in _TIMES
        ):
            text = self._print(sp.Symbol(expr.func.__name__))
            return text if exp is None else r"%s^{%s}" % (text, exp)
        return super()._print_Function(expr, exp)


def tex(obj, **settings) -> str:
    """LaTeX of a SymPy object (with :class:`GearLatexPrinter`).

    >>> tex(sp.Derivative(R.theta_p(M.t), M.t, 2))
    '\\\\ddot{\\\\theta}_{p}'
    """
    return GearLatexPrinter(settings).doprint(obj)


def m(obj, **settings) -> str:
    """Inline math ``$...$`` of a SymPy object, for prose."""
    return "$" + tex(obj, **settings) + "$"


_LINE = 72  # estimated visible characters of a display line before a sum is broken


def _width(latex: str) -> int:
    """A rough visible width of a LaTeX math string: commands count 1, fractions their wider part."""
    s = re.sub(r"\\(left|right)\b", "", latex)
    s = re.sub(r"\^\{[^{}]*\}", "x", s)
    while True:
        new = re.sub(r"\\frac\{([^{}]*)\}\{([^{}]*)\}", lambda mt: max(mt.group(1), mt.group(2), key=len), s)
        if new == s:
            break
        s = new
    s = re.sub(r"\\[a-zA-Z]+", "x", s)
    return len(re.sub(r"[{}\s]", "", s))


def _terms(expr: sp.Expr, printer: GearLatexPrinter) -> list[tuple[str, str]]:
    """(sign, latex) of the terms of an Add in the printer's order."""
    out = []
    for term in printer._as_ordered_terms(expr, order=None):
        s = printer._print(term)
        if s.startswith("- "):
            out.append(("-", s[2:]))
        elif s.startswith("-"):
            out.append(("-", s[1:]))
        else:
            out.append(("+", s))
    return out


def _broken(expr: sp.Expr, width: int) -> list[str]:
    """An Add split into lines of at most ~width visible characters (first line without a leading +)."""
    printer = GearLatexPrinter({})
    lines: list[str] = []
    cur = ""
    for i, (sign, body) in enumerate(_terms(expr, printer)):
        if i == 0:
            cur = ("- " if sign == "-" else "") + body
            continue
        piece = f" {sign} {body}"
        if _width(cur + piece) > width:
            lines.append(cur)
            cur = f"{sign} {body}"
        else:
            cur += piece
    lines.append(cur)
    return lines


def _column(vec: sp.MatrixBase, width: int, settings: dict) -> str:
    """A column vector as SymPy prints it, each entry wider than ``width`` a sum broken over
    lines (an ``aligned`` block in its row), so a field of many harmonics stays in the margins.

    >>> _column(sp.Matrix([M.x2, 1]), 72, {})
    '\\\\left[\\\\begin{matrix}x_{2}\\\\\\\\1\\\\end{matrix}\\\\right]'
    """
    rows = []
    for entry in vec:
        text = tex(entry, **settings)
        if isinstance(entry, sp.Add) and _width(text) > width:
            parts = _broken(entry, width - 3)
            text = "\\begin{aligned}[t] & " + " \\\\ &\\quad ".join(parts) + " \\end{aligned}"
        rows.append(text)
    return "\\left[\\begin{matrix}" + "\\\\".join(rows) + "\\end{matrix}\\right]"


def display(obj, **settings) -> str:
    """A display-math block for a SymPy object; long sums of an equation are broken over lines.

    >>> display(sp.Eq(M.x1, 1))
    '\\\\begin{equation*}\\n  x_{1} = 1\\n\\\\end{equation*}'
    """
    if isinstance(obj, sp.Eq):
        lhs, rhs = tex(obj.lhs, **settings), tex(obj.rhs, **settings)
        if _width(lhs) + _width(rhs) <= _LINE:
            return "\\begin{equation*}\n  " + f"{lhs} = {rhs}" + "\n\\end{equation*}"
        if _width(lhs) <= 30 and isinstance(obj.rhs, sp.MatrixBase) and obj.rhs.cols == 1:
            return "\\begin{equation*}\n  " + f"{lhs} = {_column(obj.rhs, _LINE - _width(lhs) - 3, settings)}" + "\n\\end{equation*}"
        if _width(lhs) <= 30 and isinstance(obj.rhs, sp.Add):
            parts = _broken(obj.rhs, _LINE - _width(lhs))
            lines = [f"{lhs} &= {parts[0]}"] + [f"&\\quad {p}" for p in parts[1:]]
        else:
            lparts = _broken(obj.lhs, _LINE) if isinstance(obj.lhs, sp.Add) else [lhs]
            rparts = _broken(obj.rhs, _LINE - 6) if isinstance(obj.rhs, sp.Add) else [rhs]
            lines = lparts[:-1]
            if _width(lparts[-1]) + _width(rparts[0]) + 1 <= _LINE:
                lines.append(f"{lparts[-1]} = {rparts[0]}")
            else:
                lines += [lparts[-1], f"= {rparts[0]}"]
            lines += rparts[1:]
            lines = [f"& {lines[0]}"] + [f"&\\quad {p}" for p in lines[1:]]
        return "\\begin{align*}\n  " + " \\\\\n  ".join(lines) + "\n\\end{align*}"
    return "\\begin{equation*}\n  " + tex(obj, **settings) + "\n\\end{equation*}"


_GREEK = {
    "alpha", "beta", "delta", "lambda", "omega", "phi", "varphi", "pi", "psi", "tau", "theta",
    "xi", "mu", "kappa",
}
_SINGLE = set("tuxenckfhqsdbF")
_TOKEN = re.compile(
    r"[A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9+\-]+|\^(?:\([^)\s]*\)|\{[^}\s]*\}|[A-Za-z0-9]+))*'*"
)


def _math_token(tok: str) -> str | None:
    core = tok.rstrip("'")
    primes = tok[len(core):]
    mt = re.fullmatch(r"([A-Za-z][A-Za-z0-9]*)(.*)", core)
    base, rest = mt.group(1), mt.group(2)
    parts = re.findall(r"(_|\^)(\([^)]*\)|\{[^}]*\}|[A-Za-z0-9+\-]+)", rest)
    looks = (
        bool(rest)
        or bool(primes)
        or base in _GREEK
        or (len(base) == 1 and base in _SINGLE)
        or re.fullmatch(r"[A-Za-z]{1,2}[0-9]+", base) is not None
    )
    if not looks or core in {"I", "a", "A"}:
        return None
    if re.fullmatch(r"dD[0-9]{2}", core):
        return tex(M.subset_symbol(core)) + primes
    if re.fullmatch(r"D[0-9]{1,2}", core):
        return tex(sp.Symbol(f"D_{core[1:]}")) + primes
    split = re.fullmatch(r"([A-Za-z]{1,2})([0-9]+)", base)
    if split:
        text = tex(sp.Symbol(f"{split.group(1)}_{split.group(2)}"))
    elif parts and parts[0][0] == "_":
        text = tex(sp.Symbol(f"{base}_{parts[0][1]}"))
        parts = parts[1:]
    else:
        text = tex(sp.Symbol(base))

    def piece(val: str) -> str:
        if val.startswith("{"):
            return val[1:-1]
        if val.startswith("("):
            return "(" + piece(val[1:-1]) + ")"
        return tex(sp.Symbol(val)) if val.isalpha() else val

    for kind, val in parts:
        text = "{%s}%s{%s}" % (text, kind, piece(val))
    return text + primes


def prose(text: str) -> str:
    """Turn a plain-ASCII explanation into LaTeX prose: math-like tokens are printed by SymPy.

    Identifiers with an index (``theta_p``, ``x2``, ``dD21``), Greek names and single-letter
    variables become inline math via :func:`tex` of a Symbol; ``->``, ``+-``, ``!=``, ``<=`` and
    ``>=`` become their symbols; code names in backticks become ``\\texttt``; LaTeX special
    characters are escaped.

    >>> prose("x2 != 0 for omega_h")
    '$x_{2}$ $\\\\neq$ 0 for $\\\\omega_{h}$'
    """
    ops = {"->": r"$\to$", "+-": r"$\pm$", "-+": r"$\mp$", "!=": r"$\neq$", "<=": r"$\leq$", ">=": r"$\geq$"}
    out = []
    i = 0
    while i < len(text):
        if text[i] == "`":
            j = text.index("`", i + 1)
            code = text[i + 1 : j]
            for ch, rep in (("\\", r"\textbackslash{}"), ("_", r"\_"), ("{", r"\{"), ("}", r"\}"), ("%", r"\%"),
                            ("&", r"\&"), ("#", r"\#"), ("'", r"\textquotesingle{}"), ("^", r"\^{}")):
                code = code.replace(ch, rep)
            out.append(r"\texttt{" + code + "}")
            i = j + 1
            continue
        two = text[i : i + 2]
        if two in ops:
            out.append(ops[two])
            i += 2
            continue
        mt = _TOKEN.match(text, i)
        if mt and (i == 0 or not text[i - 1].isalnum()):
            tok = mt.group(0)
            conv = _math_token(tok)
            out.append(f"${conv}$" if conv is not None else tok)
            i = mt.end()
            continue
        ch = text[i]
        out.append({"_": r"\_", "%": r"\%", "&": r"\&", "#": r"\#", "^": r"\^{}", "<": "$<$", ">": "$>$",
                    '"': "''" if (i > 0 and text[i - 1] not in " (") else "``", "~": r"\~{}"}.get(ch, ch))
        i += 1
    return "".join(out)


# ---------------------------------------------------------------------------------------------
# The derivation as data.


@dataclass
class Step:
    """One step: prose claim, the SymPy objects it shows, and an optional check (passed, detail)."""

    claim: str
    math: tuple = ()
    check: tuple[bool, str] | None = None


@dataclass
class Section:
    """An ordered group of steps under a title."""

    title: str
    intro: str = ""
    steps: list[Step] = field(default_factory=list)

    def add(self, claim: str, *math, check: tuple[bool, str] | None = None) -> "Section":
        """Append a step; returns self so calls can be chained."""
        self.steps.append(Step(claim, tuple(math), check))
        return self


@dataclass
class Derivation:
    """The ordered sections of the derivation; :meth:`to_latex` renders a standalone article."""

    title: str
    sections: list[Section]
    raw_blocks: dict[int, list[str]] = field(default_factory=dict)
    abstract: str = ""

    def checks(self) -> list[tuple[str, bool, str]]:
        """All (section title, passed, detail) of the steps that carry a check."""
        return [(s.title, st.check[0], st.check[1]) for s in self.sections for st in s.steps if st.check]

    def to_latex(self) -> str:
        """The LaTeX source (deterministic)."""
        out = [_PREAMBLE.replace("@TITLE@", self.title).replace("@ABSTRACT@", self.abstract)]
        for i, sec in enumerate(self.sections):
            out.append(f"\\section{{{sec.title}}}")
            if sec.intro:
                out.append(sec.intro)
            for st in sec.steps:
                out.append(st.claim)
                for obj in st.math:
                    out.append(obj if isinstance(obj, Raw) else display(obj))
                if st.check is not None:
                    mark = r"\textbf{passed}" if st.check[0] else r"\textbf{FAILED}"
                    out.append(r"\checkline{" + mark + ": " + st.check[1] + "}")
            for block in self.raw_blocks.get(i, []):
                out.append(block)
        out.append(r"\end{document}")
        return "\n\n".join(out) + "\n"


class Raw(str):
    """A LaTeX block already rendered (a table), passed through unchanged."""


_PREAMBLE = r"""\documentclass[11pt]{article}
\usepackage[a4paper,margin=2.2cm]{geometry}
\usepackage{amsmath,amssymb}
\usepackage{booktabs}
\usepackage[T1]{fontenc}
\usepackage{textcomp}
\allowdisplaybreaks
\setlength{\parindent}{0pt}
\setlength{\parskip}{0.6ex plus 0.2ex}
\newcommand{\checkline}[1]{\par{\small\itshape Check --- #1}\par}
\title{@TITLE@}
\author{Generated by \texttt{gearsym derive}}
\date{}
\begin{document}
\sloppy
\maketitle
\begin{abstract}
@ABSTRACT@
\end{abstract}"""


def table(header: list[str], rows: list[list[str]], spec: str) -> Raw:
    """A booktabs table of already-rendered cells (``spec``: the tabular column spec)."""
    lines = [r"\begin{center}", r"\begin{tabular}{" + spec + "}", r"\toprule", " & ".join(header) + r" \\", r"\midrule"]
    lines += [" & ".join(r) + r" \\" for r in rows]
    lines += [r"\bottomrule", r"\end{tabular}", r"\end{center}"]
    return Raw("\n".join(lines))


def align(pairs: list[tuple[sp.Expr, sp.Expr]]) -> Raw:
    """An ``align*`` block of ``lhs = rhs`` lines printed from SymPy objects."""
    body = " \\\\\n  ".join(f"{tex(a)} &= {tex(b)}" for a, b in pairs)
    return Raw("\\begin{align*}\n  " + body + "\n\\end{align*}")


def eq(lhs, rhs, **_ignored) -> sp.Eq:
    """An unevaluated equation for display (a Matrix side would otherwise evaluate to False)."""
    return sp.Eq(lhs, rhs, evaluate=False)


ABSTRACT_MODEL = r"""Every formula in this document was computed by SymPy from a model object of gearsym (the class
of clearance-type gear models of He et al.\ (Discrete Dyn.\ Nat.\ Soc.\ 2018, 3498057), eq.\ (2))
and printed with \texttt{sympy.latex}; nothing is typed by hand. Each ``Check'' line reports a
symbolic verification that the code performed while writing this file."""


def model_key(model):
    """(structure, Model or None) of a ``model`` argument, for the cache."""
    from ..model.convert import as_model
    from ..model.spec import Model
    from ..params import GearParams

    if isinstance(model, GearParams):
        model = as_model(model)
    return M.resolve(model).structure, (model if isinstance(model, Model) else None)


def latex_name(name: str) -> str:
    """A model name for LaTeX text: ``_ & % # $`` escaped, other characters outside letters, digits
    and ``space . , : + -`` dropped.

    >>> latex_name("gear_pair 2{x}")
    'gear\\\\_pair 2x'
    """
    return re.sub(r"[^A-Za-z0-9 .,:+-]", lambda mt: "\\" + mt.group(0) if mt.group(0) in "_&%#$" else "", name)


def latex_engine() -> list[str] | None:
    """The command used to compile: latexmk -pdf, else pdflatex (run twice), else None."""
    if shutil.which("latexmk"):
        return ["latexmk", "-pdf", "-interaction=nonstopmode", "-halt-on-error"]
    if shutil.which("pdflatex"):
        return ["pdflatex", "-interaction=nonstopmode", "-halt-on-error"]
    return None


def compile_pdf(tex_path: str | os.PathLike[str]) -> Path | None:
    """Compile ``tex_path`` to a PDF next to it (in a temporary build folder); None without an engine.

    The PDF replaces any previous one atomically; auxiliary files stay in the temporary folder.
    Raises RuntimeError with the end of the log when compilation fails.
    """
    engine = latex_engine()
    if engine is None:
        return None
    tex_path = Path(tex_path).resolve()
    with tempfile.TemporaryDirectory(prefix="gearsym-latex-") as build:
        shutil.copy(tex_path, Path(build) / tex_path.name)
        runs = 1 if engine[0] == "latexmk" else 2
        env = dict(os.environ, SOURCE_DATE_EPOCH="0", FORCE_SOURCE_DATE="1")
        for _ in range(runs):
            proc = subprocess.run(
                [*engine, tex_path.name], cwd=build, capture_output=True, text=True, env=env, timeout=300
            )
            if proc.returncode != 0:
                log = Path(build) / tex_path.with_suffix(".log").name
                tail = log.read_text(errors="replace")[-3000:] if log.exists() else proc.stdout[-3000:]
                raise RuntimeError(f"LaTeX failed on {tex_path.name}:\n{tail}")
        pdf = tex_path.with_suffix(".pdf")
        atomic_write(pdf, (Path(build) / pdf.name).read_bytes())
    return pdf
