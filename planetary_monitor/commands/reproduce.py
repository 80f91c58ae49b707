"""``planetary-monitor reproduce [--out DIR] [--quick] [--render-only] [--quiet]``.

Reproduces Sect. 4 of the seed paper (Dong et al., Mech. Sci. 12, 1093, 2021) with the
model and writes ``DIR/paper_reproduction.md``, ``DIR/figures/*.png`` and
``DIR/figures/reproduction_summary.json`` (every number behind the verdicts). Both
excitation conventions are run; nothing is tuned to match the paper; the verdicts follow
fixed rules stated in the report (planetary_monitor.reproduction).

    planetary-monitor reproduce --out docs                 # the full run (minutes)
    planetary-monitor reproduce --out /tmp/r --quick       # smoke test (coarse, seconds)
    planetary-monitor reproduce --out docs --render-only   # rewrite the text from the numbers
"""

from __future__ import annotations

import os
import sys
from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser(
        'reproduce',
        help="reproduce the seed paper's Sect. 4 and write the report with its figures",
        description=__doc__.split('\n\n')[1],
    )
    p.add_argument(
        '--out',
        default='docs',
        help='output folder (default docs): paper_reproduction.md, figures/',
    )
    p.add_argument(
        '--quick', action='store_true', help='coarse grid and short windows: a smoke test'
    )
    p.add_argument('--quiet', action='store_true', help='no progress messages on stderr')
    p.add_argument(
        '--render-only',
        action='store_true',
        help='rewrite OUT/paper_reproduction.md from OUT/figures/reproduction_summary.json of an '
        'earlier run, without running the model (after editing the report text)',
    )
    p.set_defaults(func=run)


def command_text(out: str, quick: bool) -> str:
    """The command line the report names as its generator."""
    return (
        'planetary-monitor reproduce --out '
        + (str(out) if not os.path.isabs(out) else 'DIR')
        + (' --quick' if quick else '')
    )


def run(args) -> int:
    from planetary_monitor.reproduction.report import FigureWriter, render_only, write_report
    from planetary_monitor.reproduction.runs import run_all
    from planetary_monitor.reproduction.settings import Progress, Settings

    out = Path(args.out)
    if args.render_only:
        path = render_only(out)
        if not args.quiet:
            print(f'rewrote {path} from {out / "figures"}', file=sys.stderr)
        return 0
    st = Settings.make(args.quick)
    log = Progress(not args.quiet)
    results, elapsed = run_all(st, FigureWriter(out / 'figures'), log)
    path = write_report(out, results, st, elapsed, command_text(args.out, args.quick))
    log(f'wrote {path} ({elapsed:.0f} s)')
    return 0
