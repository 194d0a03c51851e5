"""A griffe extension for mkdocstrings: gearsym's docstrings read as Markdown.

The docstrings are written for ``help()`` and doctest (reST-flavoured plain text); griffe
renders them as Markdown.  This rewrites each docstring's text before it is parsed -- the source
is untouched:

* a run of ``>>>`` / ``...`` lines and their output becomes a fenced ``pycon`` block (Markdown
  would read ``>>>`` as nested quotes), or, inside a numpy section, starts an ``Examples``
  section (where griffe reads doctests itself);
* a numpy ``Example`` section is called ``Examples`` (the title griffe's parser knows);
* Sphinx roles ``:func:`x```, ``:class:`~a.b.C``` become inline code (``x``, ``C``);
* a paragraph ending in ``::`` ends in ``:`` (the indented block after it is a code block).
"""

from __future__ import annotations

import sys
from pathlib import Path

from griffe import Extension

sys.path.insert(0, str(Path(__file__).resolve().parent))
from generate import markdown_docstring  # noqa: E402  (docs/generate.py: plain string work, tested)


class GearsymDocstrings(Extension):
    """Rewrite every docstring of the loaded objects (see the module docstring)."""

    def on_instance(self, *, node, obj, agent, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = markdown_docstring(obj.docstring.value)
