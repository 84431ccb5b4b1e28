"""bag_info: what `ros2 bag info` prints, plus each topic's rate."""
from __future__ import annotations

import argparse
import sys
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from .reader import open_bag


def _fmt_time(ns: int) -> str:
    dt = datetime.fromtimestamp(ns / 1e9, tz=timezone.utc)
    return f'{dt:%b %d %Y %H:%M:%S}.{ns % 10**9:09d} ({ns // 10**9}.{ns % 10**9:09d})'


def _fmt_size(n: float) -> str:
    for unit in ('B', 'KiB', 'MiB', 'GiB'):
        if n < 1024 or unit == 'GiB':
            return f'{n:.1f} {unit}' if unit != 'B' else f'{n} B'
        n /= 1024
    return f'{n:.1f} GiB'


def summary(path: str | Path) -> dict:
    """Topics, types, counts, rates, duration of a bag (as a dict). A topic's rate is over
    its own span (its first to its last message), not the bag's: a topic discovered seconds
    after the recording began, or one that stopped, is not reported slower than it ran."""
    path = Path(path)
    with open_bag(path) as reader:
        duration_ns = max(reader.end_time - reader.start_time, 0)
        topics: dict[str, dict[str, Any]] = {}
        for c in reader.connections:
            t = topics.setdefault(c.topic, {'type': c.msgtype, 'count': 0,
                                            'serialization_format': 'cdr'})
            t['count'] += c.msgcount
        span: dict[str, list[int]] = {}
        for c, stamp, _raw in reader.messages():
            first_last = span.setdefault(c.topic, [stamp, stamp])
            first_last[0], first_last[1] = min(first_last[0], stamp), max(first_last[1], stamp)
        for name, t in topics.items():
            first, last = span.get(name, (0, 0))
            t['rate_hz'] = (t['count'] - 1) / ((last - first) / 1e9) if last > first and \
                t['count'] > 1 else 0.0
        files = sorted(path.glob('*.mcap')) + sorted(path.glob('*.db3'))
        return {
            'path': str(path), 'files': [f.name for f in files],
            'size_bytes': sum(f.stat().st_size for f in files),
            'storage': 'mcap' if any(f.suffix == '.mcap' for f in files) else 'sqlite3',
            'duration_s': duration_ns / 1e9, 'start_ns': reader.start_time,
            'end_ns': reader.end_time, 'message_count': reader.message_count,
            'topics': topics,
        }


def format_summary(s: dict) -> str:
    lines = [
        f"Files:             {', '.join(s['files'])}",
        f"Bag size:          {_fmt_size(s['size_bytes'])}",
        f"Storage id:        {s['storage']}",
        f"Duration:          {s['duration_s']:.9f}s",
        f"Start:             {_fmt_time(s['start_ns'])}",
        f"End:               {_fmt_time(s['end_ns'])}",
        f"Messages:          {s['message_count']}",
    ]
    width = max((len(t) for t in s['topics']), default=0)
    for i, (name, t) in enumerate(sorted(s['topics'].items())):
        lead = 'Topic information: ' if i == 0 else ' ' * 19
        lines.append(f"{lead}Topic: {name:<{width}} | Type: {t['type']} | Count: {t['count']} | "
                     f"Rate: {t['rate_hz']:.1f} Hz | Serialization Format: "
                     f"{t['serialization_format']}")
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('bag', help='rosbag2 directory')
    args = parser.parse_args(argv)
    try:
        print(format_summary(summary(args.bag)))
    except FileNotFoundError as err:
        print(f'bag_info: {err}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
