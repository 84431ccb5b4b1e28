"""bag_recover: rebuild a bag whose recorder was killed (like `ros2 bag reindex`).

A recorder killed with SIGKILL leaves an MCAP file without summary and a directory without
metadata.yaml. This reads the file as a stream up to the last complete record, keeps every
message of the complete chunks, and writes a complete bag (metadata.yaml, summary, index)
to ``<bag>_recovered`` (or in place with --in-place, keeping the original as *.mcap.cut).
"""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from mcap.exceptions import McapError
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from rosbags.rosbag2.metadata import parse_qos

from .types import typestore_for
from .writer import BagWriter


def read_salvage(mcap_file: Path) -> tuple[dict, dict, list]:
    """(schemas, channels, messages) of every complete record of a possibly cut MCAP."""
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[Message] = []
    with mcap_file.open('rb') as f:
        reader = StreamReader(f, skip_magic=False, emit_chunks=False)
        try:
            for rec in reader.records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
                elif isinstance(rec, Message):
                    messages.append(rec)
        except (McapError, EOFError, ValueError, OSError):
            pass          # the cut: everything before it is kept
        except Exception as err:  # noqa: BLE001 - zstd/struct errors of a torn chunk
            print(f'bag_recover: stopped at a damaged record ({type(err).__name__})',
                  file=sys.stderr)
    return schemas, channels, messages


def recover(bag: Path, out: Path | None = None, in_place: bool = False) -> tuple[Path, int]:
    files = sorted(bag.glob('*.mcap'))
    if len(files) != 1:
        raise FileNotFoundError(f'{bag}: expected one .mcap file, found {len(files)}')
    schemas, channels, messages = read_salvage(files[0])
    msgdefs = {s.name: s.data.decode() for s in schemas.values()}
    store = typestore_for(msgdefs, schemas=msgdefs)
    target = (bag.parent / f'.{bag.name}.recovering') if in_place else (
        out or bag.with_name(bag.name + '_recovered'))
    if target.exists():
        shutil.rmtree(target)
    writer = BagWriter(target, store, flush_period_s=1e9)
    conns = {}
    for cid, ch in channels.items():
        qos = parse_qos(ch.metadata.get('offered_qos_profiles', '')) if ch.metadata else []
        conns[cid] = writer.add_topic(ch.topic, schemas[ch.schema_id].name, qos)
    for m in sorted(messages, key=lambda m: m.log_time):
        writer.write(conns[m.channel_id], m.log_time, m.data)
    writer.close()
    if in_place:
        files[0].rename(files[0].with_suffix('.mcap.cut'))
        new = target / f'{target.name}.mcap'
        shutil.move(str(new), str(bag / f'{bag.name}.mcap'))
        meta = (target / 'metadata.yaml').read_text().replace(target.name, bag.name)
        (bag / 'metadata.yaml').write_text(meta)
        shutil.rmtree(target)
        target = bag
    return target, len(messages)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('bag', type=Path)
    parser.add_argument('-o', '--output', type=Path, default=None)
    parser.add_argument('--in-place', action='store_true')
    args = parser.parse_args(argv)
    try:
        target, n = recover(args.bag, args.output, args.in_place)
    except FileNotFoundError as err:
        print(f'bag_recover: {err}', file=sys.stderr)
        return 1
    print(f'recovered {n} messages into {target}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
