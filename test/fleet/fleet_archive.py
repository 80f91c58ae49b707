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
#: The archive's gearbox (a pipeline parameter stored in each bag's description).
HARDWARE_ID = 'rig1_gearbox'


def shifted_copy(src: Path, dst: Path, start_s: float, hardware_id: str = '') -> Path:
    """Copy a bag re-dated to start at ``start_s`` (bag time and message stamps), with its
    gearbox description (and ``hardware_id`` among its pipeline parameters, if given);
    the vibration, speed and prediction topics only."""
    with open_bag(src) as reader, BagWriter(dst) as writer:
        offset_s = start_s - reader.start_s
        off_ns = int(round(offset_s * 1e9))
        description = reader.description()
        if description is not None:
            if hardware_id:
                pipeline = dict(description.pipeline, hardware_id=hardware_id)
                description = dataclasses.replace(description, pipeline=pipeline)
            writer.write_description(description, reader.start_ns + off_ns)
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
