"""Message types for bags: a rosbags type store that knows every installed interface.

rosbags ships the standard ROS 2 Jazzy types; anything else (lab_robots_msgs, or any
package on AMENT_PREFIX_PATH) is read from its ``share/<pkg>/msg/<Type>.msg`` file, with its
dependencies, so the bag's ``ros2msg`` schema and RIHS01 hash are those of the real type.
"""
from __future__ import annotations

import importlib
import os
from pathlib import Path
from typing import Any, Iterable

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
    the padding, which rosbags refuses and which differ run to run; the bytes here are the
    type store's serialization of the same values (deterministic; ~30 us a JointState)."""

    def __init__(self) -> None:
        self.store = get_typestore(Stores.ROS2_JAZZY)
        self._defs: dict[type, tuple[Any, str]] = {}

    def __call__(self, msg: Any) -> bytes:
        from rclpy.serialization import serialize_message
        entry = self._defs.get(type(msg))
        if entry is None:
            name = ros_type_of(msg)
            typestore_for([name], store=self.store)
            entry = self._defs[type(msg)] = (self.store.get_msgdef(name), name)
        msgdef, name = entry
        raw = serialize_message(msg)
        value, _ = msgdef.deserialize_cdr_le(raw[4:], 0, msgdef.cls, self.store)
        return bytes(self.store.serialize_cdr(value, name))
