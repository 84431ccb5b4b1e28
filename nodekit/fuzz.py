"""Hypothesis strategies for any ROS 2 message type, from its rosidl introspection: every
field drawn from the values that break nodes (NaN, +-inf, +-1e308, empty and oversized
arrays, wrong lengths, names that do not match, stamps zero, in the past, in the future),
and mutations of a real message (one field replaced: mismatched names/lengths, one NaN,
one stamp moved) so most of a message stays plausible and reaches deep into a node.
"""
from __future__ import annotations

import time
from typing import Any, Literal

import numpy as np
from hypothesis import strategies as st

INT_RANGES = {'int8': (-2**7, 2**7 - 1), 'uint8': (0, 2**8 - 1), 'byte': (0, 255),
              'char': (0, 255), 'octet': (0, 255),
              'int16': (-2**15, 2**15 - 1), 'uint16': (0, 2**16 - 1),
              'int32': (-2**31, 2**31 - 1), 'uint32': (0, 2**32 - 1),
              'int64': (-2**63, 2**63 - 1), 'uint64': (0, 2**64 - 1)}
MAX_SEQUENCE = 64           # an oversized array: longer than any of the graphs' messages
# stamps relative to now, s: zero is separate; past, just past, present, future, far future
STAMP_OFFSETS = (-1e6, -10.0, -0.5, -0.05, -0.001, 0.0, 0.001, 0.05, 0.5, 10.0, 1e6)


def _floats(width: Literal[16, 32, 64]) -> st.SearchStrategy:
    big = 3.4e38 if width == 32 else 1e308
    return st.one_of(st.sampled_from([0.0, -0.0, float('nan'), float('inf'), -float('inf'),
                                      big, -big, 1e-300 if width == 64 else 1e-38]),
                     st.floats(width=width, allow_nan=True, allow_infinity=True))


def _stamp() -> st.SearchStrategy:
    from builtin_interfaces.msg import Time

    def at(offset: float) -> Time:
        t = max(0.0, time.time() + offset)           # drawn just before it is sent
        sec = min(int(t), 2**31 - 1)
        return Time(sec=sec, nanosec=int((t - int(t)) * 1e9) % 1_000_000_000)
    return st.one_of(st.just(Time()), st.builds(at, st.sampled_from(STAMP_OFFSETS)),
                     st.builds(Time, sec=st.integers(-2**31, 2**31 - 1),
                               nanosec=st.integers(0, 2**32 - 1)))


def message_class(type_name: str) -> type:
    """``pkg/msg/Type`` or ``pkg/Type`` (a nested field's type) -> the Python class."""
    from .bags.types import message_class as of_type
    return of_type(type_name if type_name.count('/') == 2 else
                   type_name.replace('/', '/msg/', 1))


def _element(t: str) -> st.SearchStrategy:
    if t in ('double', 'float64'):
        return _floats(64)
    if t in ('float', 'float32'):
        return _floats(32)
    if t == 'boolean':
        return st.booleans()
    if t in INT_RANGES:
        lo, hi = INT_RANGES[t]
        return st.one_of(st.sampled_from([lo, hi, 0]), st.integers(lo, hi))
    if t.startswith('string') or t.startswith('wstring'):
        return st.one_of(st.sampled_from(['', 'enable', 'disable', 'pause', 'resume', 'x' * 300]),
                         st.text(max_size=20))
    if t == 'builtin_interfaces/Time':
        return _stamp()
    return strategy_for(message_class(t))


def field_strategy(t: str) -> st.SearchStrategy:
    """One field of rosidl type string ``t`` (``double``, ``sequence<double>``,
    ``double[3]``, ``sequence<geometry_msgs/Pose, 10>``, ``std_msgs/Header`` ...)."""
    if t.startswith('sequence<'):
        inner = t[len('sequence<'):-1]
        bound = None
        if ',' in inner:
            inner, b = inner.rsplit(',', 1)
            bound = int(b)
        elem = _element(inner.strip())
        size = MAX_SEQUENCE if bound is None else bound
        lists = st.lists(elem, max_size=size)
        if inner.strip() in ('double', 'float'):
            return st.one_of(lists, st.builds(list, st.lists(elem, min_size=size,
                                                             max_size=size)))
        return lists
    if t.endswith(']') and '[' in t:
        inner, count = t[:-1].split('[')
        n = int(count)
        return st.lists(_element(inner), min_size=n, max_size=n)
    return _element(t)


def strategy_for(cls: Any) -> st.SearchStrategy:
    """Whole messages of ``cls``, every field drawn."""
    fields = cls.get_fields_and_field_types()
    return st.builds(lambda **kw: _make(cls, kw),
                     **{f: field_strategy(t) for f, t in fields.items()})


def _make(cls: type, values: dict[str, Any]) -> Any:
    msg = cls()
    for f, v in values.items():
        _set(msg, f, v)
    return msg


def _set(msg: Any, field: str, value: Any) -> None:
    cur = getattr(msg, field)
    if isinstance(cur, np.ndarray):
        value = np.array(value, dtype=cur.dtype)
    elif hasattr(cur, 'typecode'):                   # array.array of a sequence
        import array
        value = array.array(cur.typecode, value)
    setattr(msg, field, value)


def _paths(cls: Any, prefix: tuple = ()) -> list[tuple[tuple, str]]:
    """Every field path of ``cls`` (nested messages included) with its type string."""
    out = []
    for f, t in cls.get_fields_and_field_types().items():
        path = prefix + (f,)
        out.append((path, t))
        if '/' in t and not t.startswith('sequence') and '[' not in t and \
                t != 'builtin_interfaces/Time':
            out += _paths(message_class(t), path)
    return out


def mutations_of(sample: Any) -> st.SearchStrategy:
    """Copies of the real message ``sample`` with one field (at any depth) replaced."""
    import copy
    paths = _paths(type(sample))

    @st.composite
    def mutate(draw: Any) -> Any:
        path, t = draw(st.sampled_from(paths))
        value = draw(field_strategy(t))
        msg = copy.deepcopy(sample)
        target = msg
        for f in path[:-1]:
            target = getattr(target, f)
        _set(target, path[-1], value)
        return msg
    return mutate()


def fuzz_strategy(cls: type, sample: Any | None) -> st.SearchStrategy:
    """Half whole random messages, half mutations of a real one (when there is one)."""
    whole = strategy_for(cls)
    return whole if sample is None else st.one_of(whole, mutations_of(sample))
