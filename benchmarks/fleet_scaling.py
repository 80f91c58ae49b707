"""Fleet re-analysis scaling: the bundled bags x N through ``analyze-fleet``, 1 and 2 workers.

    python benchmarks/fleet_scaling.py [--copies N] [--workers 1 2] [--no-figures]

Copies every bag of ``bags/`` N times (default 3) into a temporary archive, runs
``planetary-monitor analyze-fleet ARCHIVE --workers W --out DIR --json`` once per worker
count as a separate process, and prints bags per second for each (from the run's own
``elapsed_s``: cluster start, every task, the tables and the report) and the ratio to one
worker. Goal on a 2-core machine: 2 workers >= 1.4 x one worker. Verdicts must not depend
on the worker count; the script checks that they are equal.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--copies', type=int, default=3, help='copies of each bundled bag')
    ap.add_argument('--workers', type=int, nargs='+', default=[1, 2])
    ap.add_argument('--no-figures', action='store_true', help="skip each bag's figures")
    args = ap.parse_args()
    bags = sorted(p for p in (REPO / 'bags').iterdir() if (p / 'metadata.yaml').is_file())
    with tempfile.TemporaryDirectory(prefix='pm_fleet_bench_') as tmp:
        archive = Path(tmp) / 'archive'
        for i in range(args.copies):
            for bag in bags:
                shutil.copytree(bag, archive / f'copy{i}' / bag.name)
        n = args.copies * len(bags)
        print(f'{n} bags ({len(bags)} bundled x {args.copies}); {os.cpu_count()} CPUs')
        results = {}
        for w in args.workers:
            cmd = [
                sys.executable, '-m', 'planetary_monitor', 'analyze-fleet', str(archive),
                '--workers', str(w), '--out', str(Path(tmp) / f'out{w}'), '--json',
                '--no-progress',
            ]  # fmt: skip
            if args.no_figures:
                cmd.append('--no-figures')
            t0 = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
            wall = time.perf_counter() - t0
            if proc.returncode not in (0, 1):
                print(proc.stderr[-2000:], file=sys.stderr)
                return 1
            doc = json.loads(proc.stdout)
            analysed = len(doc['bags'])
            results[w] = doc
            print(
                f'workers={w}: {analysed} bags in {doc["elapsed_s"]:.1f} s '
                f'(process {wall:.1f} s): {analysed / doc["elapsed_s"]:.2f} bags/s'
                + (f'; {len(doc["failed"])} failed' if doc['failed'] else '')
            )
        base = min(results)
        verdicts = {
            w: sorted((Path(b['bag']).name, b['worst_level']) for b in d['bags'])
            for w, d in results.items()
        }
        same = all(v == verdicts[base] for v in verdicts.values())
        print(f'verdicts equal across worker counts: {same}')
        for w, doc in results.items():
            if w != base:
                ratio = (len(doc['bags']) / doc['elapsed_s']) / (
                    len(results[base]['bags']) / results[base]['elapsed_s']
                )
                print(f'ratio {w} workers / {base} worker: {ratio:.2f} (goal >= 1.4 for 2)')
    return 0 if same else 1


if __name__ == '__main__':
    sys.exit(main())
