"""Message types for bags: a rosbags type store that knows every installed interface.

rosbags ships the standard ROS 2 Jazzy types; anything else (lab_robots_msgs, or any
package on AMENT_PREFIX_PATH) is read from its ``share/<pkg>/msg/<Type>.msg`` file, with its
dependencies, so the bag's ``ros2msg`` schema and RIHS01 hash are those of the real type.
"""
from __future__ import annotations

import importlib
import operator
import os
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore


def _share_dirs() -> list[Path]:
    return [Path(p) / 'share' for p in os.environ.get('AMENT_PREFIX_PATH', '').split(':') if p]


def find_interface_file(msgtype: str) -> Path | None:
    """``pkg/msg/Type`` -> the installed ``.msg`` file, if any."""
    pkg, kind, name = msgtype.split('/')
    for share in _share_dirs():
        f = share / pkg / kind / f'{name}.msg'
        if f.is_file():
            return f
    return None


def typestore_for(msgtypes: Iterable[str], schemas: dict[str, str] | None = None,
                  store: Typestore | None = None) -> Typestore:
    """A Jazzy type store (or ``store``) extended with ``msgtypes`` and their dependencies.

    Types rosbags does not know are taken from ``schemas`` (msgtype -> ros2msg text, e.g. the
    schema records of a bag) or else from the installed interface files."""
    store = get_typestore(Stores.ROS2_JAZZY) if store is None else store
    pending = list(msgtypes)
    seen: set[str] = set()
    while pending:
        t = pending.pop()
        if t in seen or t in store.fielddefs:
            continue
        seen.add(t)
        if schemas and t in schemas:
            text = schemas[t]
        else:
            f = find_interface_file(t)
            if f is None:
                raise LookupError(f'message type {t} is neither known to rosbags nor '
                                  'installed on AMENT_PREFIX_PATH')
            text = f.read_text()
        types = get_types_from_msg(text, t)
        new = {k: v for k, v in types.items() if k not in store.fielddefs}
        # register what is complete; queue unknown dependencies first
        deps = _dependencies(types) - set(store.fielddefs) - set(types)
        if deps:
            pending.append(t)
            seen.discard(t)
            pending.extend(deps)
            continue
        store.register(new)
    return store


def _dependencies(types: dict[str, Any]) -> set[str]:
    deps: set[str] = set()
    for _, (_, fields) in types.items():
        for _, fdesc in fields:
            deps |= _names_in(fdesc)
    return deps


def _names_in(fdesc: Any) -> set[str]:
    kind, rest = fdesc
    name = getattr(kind, 'name', str(kind))
    if name == 'NAME':
        return {rest}
    if name in ('ARRAY', 'SEQUENCE'):
        return _names_in(rest[0])
    return set()


def message_class(msgtype: str) -> type:
    """The rclpy message class of ``pkg/msg/Type``."""
    pkg, kind, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


def ros_type_of(msg: Any) -> str:
    """``pkg/msg/Type`` of an rclpy message object."""
    cls = type(msg)
    pkg, kind = cls.__module__.split('.')[:2]
    return f'{pkg}/{kind}/{cls.__name__}'


class CdrSerializer:
    """rclpy message -> its exact CDR bytes, as a DDS reader takes them (encapsulation header
    included). ``rclpy.serialization.serialize_message`` is not that: rmw_fastrtps returns its
    estimate of the size (8 bytes too many for a JointState) with the buffer's stale bytes in
    the padding, which rosbags refuses and which differ run to run. Here the type store
    serializes the message's own values (deterministic), read through a plan per type made
    once from the type's definition: arrays by their buffer, no message built twice (a
    JointState ~10 us, a 5.8 kB MarkerArray ~0.3 ms: bench/bench_cdr.py)."""

    def __init__(self) -> None:
        self.store = get_typestore(Stores.ROS2_JAZZY)
        self._plans: dict[str, Callable[[Any], Any]] = {}
        self._names: dict[type, str] = {}

    def __call__(self, msg: Any) -> bytes:
        name = self._names.get(type(msg))
        if name is None:
            name = self._names[type(msg)] = ros_type_of(msg)
            typestore_for([name], store=self.store)
        return bytes(self.store.serialize_cdr(self._plan(name)(msg), name))

    def _plan(self, name: str) -> Callable[[Any], Any]:
        """A function: rclpy message of type ``name`` -> the type store's message."""
        plan = self._plans.get(name)
        if plan is not None:
            return plan
        msgdef = self.store.get_msgdef(name)
        cls: Any = msgdef.cls
        fields = [(f, self._field(desc)) for f, desc in msgdef.fields]
        if [f for f, _ in fields] == ['structure_needs_at_least_one_member']:
            def plan(msg: Any) -> Any:              # an empty message (std_msgs/Empty)
                return cls(0)
        elif all(conv is _same for _, conv in fields):       # a Point, a Time: as they are
            values = operator.attrgetter(*[f for f, _ in fields])
            if len(fields) == 1:
                def plan(msg: Any) -> Any:
                    return cls(values(msg))
            else:
                def plan(msg: Any) -> Any:
                    return cls(*values(msg))
        else:
            def plan(msg: Any) -> Any:
                return cls(*[conv(getattr(msg, f)) for f, conv in fields])

        self._plans[name] = plan
        return plan

    def _field(self, desc: Any) -> Callable[[Any], Any]:
        kind, rest = desc
        kind = kind.name
        if kind == 'NAME':
            name: str = rest
            return lambda v: self._plan(name)(v)
        if kind == 'BASE':
            return _BASE.get(rest[0], _same)
        sub, _ = rest
        if sub[0].name == 'BASE' and sub[1][0] in _DTYPES:
            dtype = _DTYPES[sub[1][0]]
            if sub[1][0] in ('byte', 'char'):
                return lambda v: np.frombuffer(b''.join(v) if isinstance(v, list) else
                                               bytes(v), dtype)
            return lambda v: np.asarray(v, dtype)
        conv = self._field(sub)
        if conv is _same:                      # strings: the list as it is
            return list
        return lambda v: [conv(x) for x in v]


def _same(v: Any) -> Any:
    return v


_DTYPES = {t: np.dtype(t) for t in ('int8', 'int16', 'int32', 'int64', 'uint8', 'uint16',
                                    'uint32', 'uint64', 'float32', 'float64')}
_DTYPES.update(byte=np.dtype('uint8'), char=np.dtype('uint8'), bool=np.dtype('bool'))
# rclpy gives a byte as bytes of length 1 and a char as a one-character str; rosbags an int
_BASE: dict[str, Callable[[Any], Any]] = {
    'byte': lambda v: v[0] if isinstance(v, (bytes, bytearray)) else v,
    'char': lambda v: ord(v) if isinstance(v, str) else v,
}
