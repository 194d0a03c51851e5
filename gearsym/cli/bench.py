"""``gearsym bench [--quick] [--json] [--write-report FILE.md]``: measure this machine."""

from __future__ import annotations

import argparse
import sys
import tempfile

from .. import defaults as D
from .common import OutputFile, add_config_option, add_force_option, check_writable, guard_new_file, guard_output, positive_int, written


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``bench`` sub-command to the ``gearsym`` parser."""
    p = sub.add_parser("bench", help="benchmarks: SciPy baseline, sweeps, Lyapunov, 2-D map, accuracy")
    p.add_argument("--quick", action="store_true", help="smaller sizes of the same workloads")
    p.add_argument("--json", action="store_true",
                   help='print {"machine": {...}, "workloads": [...]} as JSON')
    p.add_argument("--write-report", metavar="FILE.md", default=None, type=OutputFile((".md",)),
                   help="write the Markdown report (e.g. reports/benchmarks.md) from this run")
    p.add_argument("--workers", type=positive_int, default=2,
                   help="process-pool size for the parallel workloads (default 2)")
    p.add_argument("--work-precision", metavar="FILE.png", nargs="?", default=None,
                   const="reports/figures/work_precision.png",
                   help="also run the work-precision comparison and write its diagram "
                        "(default reports/figures/work_precision.png; the table goes into "
                        "--write-report)")
    p.add_argument("--no-dask", action="store_true", help="skip the Dask LocalCluster run")
    p.add_argument("--rows", choices=("all", "paper", "bearing", "latency", "table-build"), default="all",
                   help="which rows: all (default), paper (the paper-model and general-model "
                        "rows), bearing (the bearing-clearance model, n = 3), latency (the "
                        "CLI's start-up, warm / cold / first run, against the numeric-stack "
                        "import; all includes it without --quick) or table-build (the "
                        "propagator tables for a new omega, paper and bearing models)")
    p.add_argument("--no-peers", action="store_true",
                   help="skip the library peers' rows (diffrax; run only with the peers extra)")
    p.add_argument("--against", metavar="REV", default=None,
                   help="also time the paper-model rows of another gearsym -- a git revision "
                        "(e.g. the commit of a stored reports/benchmarks.md) or a source tree -- "
                        "and this tree's, in fresh interpreters, alternating, each row's minimum "
                        "over --rounds rounds, and report the ratios (target 1.10x, the issues' constraint)")
    p.add_argument("--rounds", type=positive_int, default=D.BENCH_AGAINST_ROUNDS,
                   help=f"rounds of the --against comparison (default {D.BENCH_AGAINST_ROUNDS})")
    p.add_argument("--progress", action="store_true", help="one line per step on stderr")
    add_config_option(p)
    add_force_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``gearsym bench`` with the parsed options; returns the exit status."""
    from ..numeric.bench import format_table, run_bench, to_json_text, write_report
    from ..plotting.bench import plot_work_precision
    from ..numeric.bench.against import compare_against, comparison_markdown, resolve_reference
    from ..errors import InputError
    from .bifurcation import command_line

    if args.rounds != D.BENCH_AGAINST_ROUNDS and not args.against:
        raise InputError(f"--rounds {args.rounds}: only meaningful with --against REV")
    report_path = check_writable(args.write_report, "--write-report") if args.write_report else None
    if report_path is not None:
        guard_output(report_path, "benchmarks", args.force, "--write-report")
    fig_path = (guard_new_file(args.work_precision, "--work-precision", args.force)
                if args.work_precision else None)
    with tempfile.TemporaryDirectory(prefix="gearsym-ref-") as work:
        # a bad --against fails here, before anything runs
        ref_tree = resolve_reference(args.against, work) if args.against else None
        rep = run_bench(quick=args.quick, progress=args.progress, workers=args.workers,
                        dask=False if args.no_dask else None, work_precision=fig_path is not None,
                        rows=args.rows, peers=not args.no_peers)
        if ref_tree is not None:
            cmp_ = compare_against(args.against, rounds=args.rounds, quick=args.quick,
                                   workers=args.workers,
                                   dask=not args.no_dask,
                                   progress=args.progress, tree=ref_tree)
            rep.comparison = cmp_.as_json()
    if fig_path is not None:
        plot_work_precision(rep.work_precision, fig_path)
    if report_path is not None:
        write_report(rep, report_path, command_line(), figure=fig_path)
    if args.json:
        sys.stdout.write(to_json_text(rep))
    else:
        m = rep.machine
        sys.stdout.write(f"{m['cpu_model']}, {m['cores_available']} cores, Python {m['python']}, "
                         f"numpy {m['numpy']}; warm-up {rep.warmup_seconds:.2f} s (excluded)\n")
        if rep.workloads:  # none with --rows latency
            sys.stdout.write(format_table(rep) + "\n")
        for n in rep.notes:
            sys.stdout.write(f"note: {n}\n")
        if rep.comparison is not None:
            sys.stdout.write("\n".join(comparison_markdown(rep.comparison)))
        if rep.latency is not None:
            from ..numeric.bench.latency import latency_markdown

            sys.stdout.write("\n".join(latency_markdown(rep.latency)) + "\n")
        if fig_path is not None:
            sys.stdout.write(f"wrote {fig_path}\n")
        if report_path is not None:
            sys.stdout.write(written([str(report_path)]) + "\n")
    # exit 1 only when a correctness check fails; missed time targets are reported, not fatal
    wrong = [w for w in rep.workloads if w.target_diff is not None and w.max_abs_diff is not None
             and w.max_abs_diff > w.target_diff]
    return 1 if wrong else 0
