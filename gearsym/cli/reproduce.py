"""``gearsym reproduce [--out reports] [--quick] [--workers N] [--json]``: every paper figure and REPORT.md."""

from __future__ import annotations

import argparse

from .common import positive_int, add_force_option, add_io_options, check_writable_dir, emit, guard_output, written


def register(sub) -> None:
    """Add the ``reproduce`` sub-command."""
    p = sub.add_parser("reproduce", help="regenerate the paper's figures and REPORT.md")
    p.add_argument("--out", default="reports", metavar="DIR",
                   help="output folder: DIR/figures/*.png|pdf and DIR/REPORT.md (default reports)")
    p.add_argument("--quick", action="store_true", help="coarser sweeps, same figures (<= 60 s)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--workers", type=positive_int, default=None, metavar="N",
                   help="processes: 2 computes the response and bearing sections beside the paper's "
                        "figures, 1 is serial; the same files either way (default 2 where the "
                        "machine has two CPUs or more, else 1)")
    add_io_options(p)
    add_force_option(p, figures=False)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Validate --out, run the reproduction, print a summary."""
    from ..report.reproduce import reproduce

    guard_output(check_writable_dir(args.out) / "REPORT.md", "report", args.force)
    from . import _ARGV
    from ..report.pinning import run_pinned

    status = run_pinned(list(_ARGV))  # the CPU-independent environment (report/pinning.py)
    if status is not None:
        return status
    summary = reproduce(args.out, quick=args.quick, progress=not args.no_progress,
                        workers=args.workers)
    counts = ", ".join(f"{k}: {v}" for k, v in summary["verdicts"].items())
    text = (written([f"{args.out}/REPORT.md", f"{args.out}/figures/ ({len(summary['figures'])} figure files)"])
            + f"\n{summary['total_seconds']:.1f} s; verdicts: {counts}")
    emit(summary, args.json, text)
    return 0
