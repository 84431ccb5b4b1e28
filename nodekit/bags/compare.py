"""Two recordings of one lockstep run, compared message by message: every topic both hold,
at every header stamp both hold, byte for byte (the serialized CDR).

A lockstep run is a function of its parameters and seed (nodekit.lockstep), so two recordings
of it, one before and one after a change that should not change the robot (a refactor, a
faster executor, composition), must agree at every stamp. Each recording starts and stops at
its own wall-clock moment, so the first and last few stamps may be in one only: the
comparison is over the stamps both hold, and says how many those are. Messages without a
header (/clock) are keyed by their order; ``IGNORED`` topics (how the run went, not what
the robot did: /diagnostics, /rosout) are not compared.
"""
from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from .reader import open_bag, raw_messages
from .restamp import header_stamp_ns, starts_with_header

IGNORED = frozenset({'/diagnostics', '/rosout', '/parameter_events', '/tf', '/tf_static'})


def ignored_topic(topic: str, names: frozenset[str] = IGNORED) -> bool:
    return topic in names or topic.endswith('/markers')


@dataclass
class TopicComparison:
    topic: str
    common: int = 0                   # (stamp, index) keys both recordings hold
    only_a: int = 0
    only_b: int = 0
    differing: list[int] = field(default_factory=list)    # stamps whose bytes differ

    @property
    def same(self) -> bool:
        return self.common > 0 and not self.differing


def _keyed(bag: Path, ignored: frozenset[str]) -> dict[str, dict[tuple[int, int], bytes]]:
    """topic -> (header stamp or order, index among equal stamps) -> serialized bytes."""
    out: dict[str, dict[tuple[int, int], bytes]] = defaultdict(dict)
    seen: dict[tuple[str, int], int] = defaultdict(int)
    with open_bag(bag) as reader:
        headed = {c.topic: starts_with_header(reader.typestore, c.msgtype)
                  for c in reader.connections}
        order: dict[str, int] = defaultdict(int)
        for conn, msg in raw_messages(reader):
            if ignored_topic(conn.topic, ignored):
                continue
            if headed[conn.topic]:
                stamp = header_stamp_ns(msg.data)
            else:
                stamp = order[conn.topic]
                order[conn.topic] += 1
            i = seen[conn.topic, stamp]
            seen[conn.topic, stamp] += 1
            out[conn.topic][stamp, i] = msg.data
    return out


def compare(a: str | Path, b: str | Path, ignored: frozenset[str] = IGNORED
            ) -> dict[str, TopicComparison]:
    """Per topic of either recording: how many keys both hold and which of those differ
    (a topic in one recording only has ``common`` 0)."""
    ka, kb = _keyed(Path(a), ignored), _keyed(Path(b), ignored)
    result = {}
    for topic in sorted(set(ka) | set(kb)):
        ma, mb = ka.get(topic, {}), kb.get(topic, {})
        both = ma.keys() & mb.keys()
        result[topic] = TopicComparison(
            topic, len(both), len(ma.keys() - both), len(mb.keys() - both),
            sorted(k[0] for k in both if ma[k] != mb[k]))
    return result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('a', type=Path)
    ap.add_argument('b', type=Path)
    args = ap.parse_args(argv)
    result = compare(args.a, args.b)
    for c in result.values():
        verdict = 'same' if c.same else (f'{len(c.differing)} differ, first at '
                                         f'{c.differing[0]} ns' if c.differing else 'not in both')
        print(f'{c.topic}: {c.common} in both, {c.only_a} / {c.only_b} in one only: {verdict}')
    return 0 if result and all(c.same for c in result.values()) else 1


if __name__ == '__main__':
    sys.exit(main())
