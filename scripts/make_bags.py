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
import tempfile
from pathlib import Path

from tqdm import tqdm

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planetary_monitor.gearbox.gearset import load_gearset  # noqa: E402
from planetary_monitor.io.bag_io import bag_summary, open_bag  # noqa: E402
from planetary_monitor.io.bundled_bags import (  # noqa: E402
    BUNDLED_START_S,
    GFD_NOMINAL_RATE_HZ,
    GFD_PIPELINE,
    GFD_RECORDINGS,
    GFD_REFERENCE_CYCLES_PER_SAMPLE,
    SCENARIOS,
    add_diagnostics,
    make_rig_bag,
)
from planetary_monitor.io.description import GearboxDescription  # noqa: E402
from planetary_monitor.io.recording_import import import_recording  # noqa: E402
from planetary_monitor.monitoring.offline import analyze_bag  # noqa: E402
from planetary_monitor.monitoring.pipeline import Baseline, PipelineConfig  # noqa: E402


def _finish(raw: Path, path: Path):
    """Analyse the raw bag as the comparison node would (gear set, parameters and baseline
    from the bag's description) and write it to ``path`` with those /diagnostics added."""
    with open_bag(raw) as reader:
        description = reader.description()
    config = PipelineConfig(**dict(description.pipeline))
    baseline = Baseline.from_dict(description.baseline) if description.baseline else None
    result = analyze_bag(raw, description.gearset(), config, baseline, keep_signal=False)
    if path.exists():
        shutil.rmtree(path)
    add_diagnostics(raw, path, result.timeline)
    return result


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
    tty = sys.stderr.isatty()
    with tempfile.TemporaryDirectory(prefix='make-bags-') as tmp:
        for scenario in tqdm(jobs, desc='rig bags', unit='bag', disable=not tty):
            raw = Path(tmp) / scenario.name
            make_rig_bag(raw, scenario)
            _finish(raw, out / scenario.name)
            if not tty:
                print(f'{out / scenario.name}: written', file=sys.stderr)
        if gfd:  # the healthy recording first: its baseline goes with the faulty ones
            raw = Path(tmp) / 'gfd_healthy'
            _import_gfd(args.gfd, 'gfd_healthy', raw, None)
            final = out / 'gfd_healthy' if 'gfd_healthy' in gfd else Path(tmp) / 'healthy'
            healthy = _finish(raw, final).baseline.to_dict()
            for name in gfd:
                if name != 'gfd_healthy':
                    _import_gfd(args.gfd, name, Path(tmp) / name, healthy)
                    _finish(Path(tmp) / name, out / name)
    rows = [
        '# Bundled bags',
        '',
        'Written by `scripts/make_bags.py` (see its docstring); plain rosbag2 bags (mcap,',
        '`ros_distro: jazzy`), stamped from 2025-01-01 12:00 UTC. Each carries its gearbox',
        'description on the latched `/gearbox/description` topic (gear-set file, channels,',
        'non-default monitoring parameters; for `gfd_broken_tooth` also the healthy',
        "recording's baseline) and the `/diagnostics` of the comparison pipeline, so",
        '`planetary-monitor analyze-bag bags/NAME` needs no other argument.',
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


def _import_gfd(folder: str, name: str, raw: Path, baseline: dict | None) -> None:
    """Import one SpectraQuest recording with its gear set, parameters and (for the
    faulty one) the healthy recording's baseline stored in the bag."""
    description = GearboxDescription.for_loaded(
        load_gearset('spectraquest_gfd'), pipeline=GFD_PIPELINE, baseline=baseline
    )
    import_recording(
        Path(folder) / GFD_RECORDINGS[name],
        raw,
        sample_rate_hz=GFD_NOMINAL_RATE_HZ,
        reference_cycles_per_sample=GFD_REFERENCE_CYCLES_PER_SAMPLE,
        start_s=BUNDLED_START_S,
        description=description,
    )


if __name__ == '__main__':
    sys.exit(main())
