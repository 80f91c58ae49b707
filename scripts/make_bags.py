#!/usr/bin/env python3
"""Writes the bundled bags of bags/ (run with the project's environment):

    source scripts/env.sh && python scripts/make_bags.py [--out bags] [--only NAME ...]

Rig bags (planetary_monitor.io.bundled_bags.SCENARIOS, fixed seeds): healthy at 1500, 2000 and
2500 rpm; a 1000 -> 3000 rpm ramp; a sun, a planet and a ring tooth fault; data-quality
faults (a NaN burst, dropped blocks, a sample-rate change). Real recordings: the SpectraQuest
healthy and broken-tooth files of data/gfd/ through `planetary-monitor import`
(nominal sample rate, input-shaft frequency 0.0023245 cycles/sample). Also writes
bags/README.md with the inventory.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from tqdm import tqdm

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planetary_monitor.io.bag_io import bag_summary  # noqa: E402
from planetary_monitor.io.bundled_bags import (  # noqa: E402
    GFD_NOMINAL_RATE_HZ,
    GFD_RECORDINGS,
    GFD_REFERENCE_CYCLES_PER_SAMPLE,
    SCENARIOS,
    make_rig_bag,
)
from planetary_monitor.io.recording_import import import_recording  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', default=str(ROOT / 'bags'))
    parser.add_argument('--gfd', default=str(ROOT / 'data' / 'gfd'))
    parser.add_argument('--only', nargs='*', help='scenario names to (re)write')
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = [s for s in SCENARIOS if not args.only or s.name in args.only]
    gfd = [n for n in GFD_RECORDINGS if not args.only or n in args.only]
    for scenario in tqdm(jobs, desc='rig bags', unit='bag'):
        path = out / scenario.name
        if path.exists():
            shutil.rmtree(path)
        make_rig_bag(path, scenario)
    for name in gfd:
        path = out / name
        if path.exists():
            shutil.rmtree(path)
        import_recording(
            Path(args.gfd) / GFD_RECORDINGS[name],
            path,
            sample_rate_hz=GFD_NOMINAL_RATE_HZ,
            reference_cycles_per_sample=GFD_REFERENCE_CYCLES_PER_SAMPLE,
        )
    rows = [
        '# Bundled bags',
        '',
        'Written by `scripts/make_bags.py` (see its docstring); plain rosbag2 bags (mcap).',
        '',
        '| bag | content | duration (s) | messages | size (kB) |',
        '|---|---|---|---|---|',
    ]
    described = {s.name: s.description for s in SCENARIOS}
    described.update(
        {
            'gfd_healthy': 'SpectraQuest GFD, healthy (real data, nominal 10 kHz)',
            'gfd_broken_tooth': 'SpectraQuest GFD, one broken tooth (real data, nominal 10 kHz)',
        }
    )
    for path in sorted(p for p in out.iterdir() if p.is_dir()):
        info = bag_summary(path)
        size = sum(f.stat().st_size for f in path.rglob('*') if f.is_file()) / 1024
        rows.append(
            f'| `{path.name}` | {described.get(path.name, "")} | {info["duration_s"]:.1f} | '
            f'{info["message_count"]} | {size:.0f} |'
        )
    (out / 'README.md').write_text('\n'.join(rows) + '\n')
    print('\n'.join(rows))
    return 0


if __name__ == '__main__':
    sys.exit(main())
