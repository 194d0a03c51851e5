"""Exception types shared by the library and the command line.

``InputError`` is raised for any invalid user input (a parameter, an option, a file).  The CLI
turns it into one line on stderr and exit status 2; library users can catch it as ``ValueError``.
``NumericalFault`` is raised (or recorded as a result ``status``) when a computation cannot give a
trustworthy answer: unbounded growth, a shooting run that does not converge, and so on.
"""

from __future__ import annotations


class InputError(ValueError):
    """Invalid input: the message names the bad value and what is allowed."""


class NumericalFault(RuntimeError):
    """A computation could not produce a trustworthy result; the message says why."""
