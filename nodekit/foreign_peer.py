"""A DDS participant of another vendor (Eclipse Cyclone DDS, the ``cyclonedds`` binding from
PyPI) against a graph: what a ROS 2 install built on Cyclone, or an attacker on the lab's
network, would see of it and could do to it. Used by the tests (test_discovery,
test_command_qos); nothing in the graphs depends on it.

    python -m nodekit.foreign_peer --domain D [--peer ADDRESS] [--seconds S]
        [--interface NIC] [--command /ns/node WORD] [--watch /ns/node]

Discovery: multicast off, and with ``--peer`` unicast discovery messages sent to that address
only (Cyclone's ``Peers``: the SPDP ports of participant indices 0..9 there). It prints one
JSON object: ``matched_readers`` (the graph's readers its command writer matched),
``matched_writers`` (the graph's writers its state reader matched), ``states`` (the
operating states heard from ``--watch``, in order). What it discovers is counted on its
own endpoints: this binding's built-in discovery readers crash on the graph's samples. The
command is a ``lab_robots_msgs/StringStamped`` on ``<node>/state_command`` written with the
ROS default QoS (reliable, volatile, keep-last 10), repeated every 0.5 s once matched.
"""
import argparse
import json
import os
import sys
import time
from dataclasses import dataclass

from cyclonedds import idl
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import annotations as annotate
from cyclonedds.idl import types
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


@dataclass
@annotate.final
class Time(idl.IdlStruct, typename='builtin_interfaces::msg::dds_::Time_'):
    sec: types.int32
    nanosec: types.uint32


@dataclass
@annotate.final
class Header(idl.IdlStruct, typename='std_msgs::msg::dds_::Header_'):
    stamp: Time
    frame_id: str


@dataclass
@annotate.final
class StringStamped(idl.IdlStruct, typename='lab_robots_msgs::msg::dds_::StringStamped_'):
    header: Header
    string: str


@dataclass
@annotate.final
class OperatingState(idl.IdlStruct,
                     typename='lab_robots_msgs::msg::dds_::OperatingState_'):
    header: Header
    state: str
    is_homed: bool
    is_busy: bool
    reason: str


def _config(peer: 'str | None', interface: 'str | None') -> str:
    peers = f'<Peers><Peer address="{peer}"/></Peers>' if peer else ''
    nic = f'name="{interface}"' if interface else 'autodetermine="true"'
    return ('<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface '
            f'{nic}/></Interfaces><AllowMulticast>false</AllowMulticast>'
            f'</General><Discovery>{peers}<ParticipantIndex>auto</ParticipantIndex>'
            '<MaxAutoParticipantIndex>30</MaxAutoParticipantIndex></Discovery></Domain>'
            '</CycloneDDS>')


def main(argv: 'list[str] | None' = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--domain', type=int, required=True)
    ap.add_argument('--peer', default=None)
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--interface', default=None, help='network interface (default: Cyclone\'s '
                    'choice; lo to reach a graph on this host)')
    ap.add_argument('--command', nargs=2, metavar=('NODE', 'WORD'), default=None)
    ap.add_argument('--watch', default=None, metavar='NODE')
    ap.add_argument('--until-state', default=None, help='end once --watch reports this state')
    a = ap.parse_args(argv)
    os.environ['CYCLONEDDS_URI'] = _config(a.peer, a.interface)

    dp = DomainParticipant(a.domain)
    writer = None
    if a.command:
        qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.Volatile,
                  Policy.History.KeepLast(10))
        topic = Topic(dp, 'rt' + a.command[0] + '/state_command', StringStamped, qos=qos)
        writer = DataWriter(dp, topic, qos=qos)
    states: list[str] = []
    reader = None
    if a.watch:
        sq = Qos(Policy.Reliability.Reliable(duration(seconds=1)),
                 Policy.Durability.TransientLocal, Policy.History.KeepLast(10))
        reader = DataReader(dp, Topic(dp, 'rt' + a.watch + '/operating_state', OperatingState,
                                      qos=sq), qos=sq)
    matched = False
    next_send = 0.0
    t_end = time.monotonic() + a.seconds
    while time.monotonic() < t_end:
        if writer is not None:
            matched = matched or len(writer.get_matched_subscriptions()) > 0
            if matched and time.monotonic() >= next_send:
                writer.write(StringStamped(Header(Time(0, 0), ''), a.command[1]))
                next_send = time.monotonic() + 0.5
        if reader is not None:
            for s in reader.take(N=100):
                if not states or states[-1] != s.state:
                    states.append(s.state)
            if a.until_state and states and states[-1] == a.until_state:
                break
        time.sleep(0.05)
    print(json.dumps({'matched_readers': len(writer.get_matched_subscriptions()) if writer
                      else 0,
                      'matched_writers': len(reader.get_matched_publications()) if reader
                      else 0, 'states': states}), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
