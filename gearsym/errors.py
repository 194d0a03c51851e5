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


class OutputError(OSError):
    """An output file could not be written (disk full, file-size limit, I/O error).

    Raised by :func:`gearsym.fileio.atomic_write` after it removed its temporary file, so nothing
    partial is left; ``errno`` is the operating system's error number.  The CLI prints the one-line
    message and exits with status 1.
    """


class Stopped(Exception):
    """A long run was asked to stop (SIGTERM) and stopped cleanly after its last finished chunk.

    Every finished chunk is on disk; rerunning with ``resume=True`` (CLI: ``--resume``) finishes
    the run with exactly the uninterrupted result.  The CLI exits with :data:`EXIT_STOPPED`.
    """


#: Exit status of a command stopped by SIGTERM after saving its finished work (128 + 15, the
#: shell's convention for "terminated by signal 15").
EXIT_STOPPED = 143
