"""Fleet-test helpers: bundled bags copied to archive dates, analyze-bag's verdicts."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from planetary_monitor import cli
from planetary_monitor.blocks import SampleBlock, SpeedSample
from planetary_monitor.io.bag_io import BagWriter, open_bag

REPO = Path(__file__).resolve().parents[2]
DAY = 86400.0
#: Archive of one gearbox: bundled bags re-dated to successive days (a fault on day 3).
ARCHIVE = (
    ('2025-03-01_healthy', 'healthy_1500rpm', 1),
    ('2025-03-02_healthy', 'healthy_2000rpm', 2),
    ('2025-03-03_sun_fault', 'sun_fault_1500rpm', 3),
)
#: 2025-03-01T00:00:00Z minus one day, so day 1 is 1 March 2025.
EPOCH = 1740787200.0 - DAY


def shifted_copy(src: Path, dst: Path, start_s: float) -> Path:
    """Copy a bag re-dated to start at ``start_s`` [s since the epoch]: every stamp (bag time
    and message stamps) moved alike; the gearbox description is kept."""
    with open_bag(src) as reader, BagWriter(dst) as writer:
        offset_s = start_s - (reader.start_s or 0.0)
        off_ns = int(round(offset_s * 1e9))
        description = reader.description()
        if description is not None:
            writer.write_description(description, int(round(start_s * 1e9)))
        for topic, t_ns, obj in reader.decoded():
            if isinstance(obj, SampleBlock):
                block = dataclasses.replace(obj, stamp_s=obj.stamp_s + offset_s)
                writer.write_block(topic, block, receive_time_ns=t_ns + off_ns)
            elif isinstance(obj, SpeedSample):
                writer.write_speed(
                    topic, obj.stamp_s + offset_s, obj.speed_rad_s, receive_time_ns=t_ns + off_ns
                )
    return dst


def analyze_bag_json(bag: str | Path, capsys) -> dict:
    """What ``planetary-monitor analyze-bag BAG --json`` prints."""
    capsys.readouterr()
    cli.main(['analyze-bag', str(bag), '--json', '--no-progress'])
    return json.loads(capsys.readouterr().out)


def verdicts(doc: dict) -> tuple[str, dict]:
    """(worst level, {short check: level}) of the evaluated checks of an analyze-bag doc."""
    checks = {
        c['name'].split(': ', 1)[1]: c['worst_level'] for c in doc['checks'] if c['evaluated']
    }
    return doc['worst_level'], checks
