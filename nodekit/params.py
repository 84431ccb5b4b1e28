"""Declarative node parameters: descriptors with type, range and description, strict checks.

A node lists its parameters once as ``{name: Param(...)}``; :func:`declare_params` declares
them with ROS descriptors (so ``ros2 param describe`` shows type, range and description),
loads overrides from ``--params-file config/*.yaml`` (``ros__parameters``), checks them and
returns a plain namespace. Any invalid value raises :class:`ParameterError` naming the
parameter, the value and what is allowed; :func:`nodekit.runtime.run_node` turns that into a
message on stderr and a non-zero exit, before anything is commanded.

Parameters act or refuse: a ``live`` parameter may be set while the node runs (``ros2 param
set``; checked by the same rules, all of one call or none) and takes effect from the next
output: the node reads it at each use, or its ``on_change`` hook puts it into the running
core. Every other parameter is read-only in its descriptor, so a set is refused with the
middleware's reason ("read-only") instead of being accepted and ignored.
"""
from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Callable, Mapping, Sequence

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              ParameterException)
from rclpy.node import Node

_TYPE_NAMES = {
    bool: 'bool', int: 'integer', float: 'double', str: 'string',
}


class ParameterError(ValueError):
    """An invalid parameter value; the message names parameter, value and allowed set."""

    def __init__(self, name: str, value: Any, allowed: str) -> None:
        self.name, self.value, self.allowed = name, value, allowed
        self.node_name = ''              # the node that refused it (LabNode sets it)
        super().__init__(f"invalid parameter '{name}': value {value!r} is not allowed "
                         f"(allowed: {allowed})")


@dataclass(frozen=True)
class Param:
    """One parameter. ``range`` is inclusive and applies to every element of an array;
    ``choices`` restricts a string; ``length`` fixes an array's size; ``live``: settable
    while the node runs (else read-only)."""

    default: Any
    description: str
    range: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None
    length: int | None = None
    live: bool = False

    @property
    def is_array(self) -> bool:
        return isinstance(self.default, (list, tuple))

    @property
    def element_type(self) -> type:
        if self.is_array:
            if not self.default:
                raise TypeError('an array parameter needs a non-empty default to fix its type')
            return type(self.default[0])
        return type(self.default)

    def allowed(self) -> str:
        parts = [_TYPE_NAMES[self.element_type] + (' array' if self.is_array else '')]
        if self.length is not None:
            parts.append(f'length {self.length}')
        if self.range is not None:
            parts.append(f'in [{self.range[0]}, {self.range[1]}]')
        if self.choices is not None:
            parts.append('one of ' + ', '.join(self.choices))
        return ', '.join(parts)

    def descriptor(self, name: str) -> ParameterDescriptor:
        d = ParameterDescriptor(name=name, description=self.description,
                                read_only=not self.live)
        d.additional_constraints = self.allowed()
        if self.range is not None and not self.is_array:
            lo, hi = self.range
            if self.element_type is int:
                d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=0)]
            elif self.element_type is float:
                d.floating_point_range = [FloatingPointRange(
                    from_value=float(lo), to_value=float(hi), step=0.0)]
        return d

    def check(self, name: str, value: Any) -> Any:
        """Return the value if valid, else raise ParameterError."""
        values = list(value) if self.is_array else [value]
        if self.is_array and self.length is not None and len(values) != self.length:
            raise ParameterError(name, value, self.allowed())
        for v in values:
            if self.element_type is float:
                if not isinstance(v, (float, int)) or isinstance(v, bool) or not math.isfinite(v):
                    raise ParameterError(name, value, self.allowed())
            if self.range is not None and not (self.range[0] <= v <= self.range[1]):
                raise ParameterError(name, value, self.allowed())
            if self.choices is not None and v not in self.choices:
                raise ParameterError(name, value, self.allowed())
        return list(value) if self.is_array else value


ParamSpec = Mapping[str, Param]


def declare_params(node: Node, spec: ParamSpec,
                   on_change: Callable[[set[str]], None] | None = None) -> SimpleNamespace:
    """Declare every parameter of ``spec`` on ``node``, validate, return their values.

    Later ``ros2 param set`` calls of live parameters are checked by the same rules and
    refused when invalid (all of one call, or none); accepted values update the returned
    namespace in place, then ``on_change(names)`` applies them to the node's core. rclpy
    refuses a read-only one before this is asked.
    """
    values = SimpleNamespace()
    for name, p in spec.items():
        try:
            param = node.declare_parameter(name, p.default, p.descriptor(name))
        except InvalidParameterTypeException as exc:
            raise ParameterError(name, _override_value(node, name), p.allowed()) from exc
        except InvalidParameterValueException as exc:
            raise ParameterError(name, _override_value(node, name), p.allowed()) from exc
        except ParameterException as exc:  # pragma: no cover - other rclpy refusals
            raise ParameterError(name, _override_value(node, name), p.allowed()) from exc
        setattr(values, name.replace('.', '_'), p.check(name, param.value))

    def on_set(params: Sequence[Any]) -> SetParametersResult:
        for prm in params:
            if prm.name in spec:
                try:
                    spec[prm.name].check(prm.name, prm.value)
                except ParameterError as err:
                    return SetParametersResult(successful=False, reason=str(err))
        return SetParametersResult(successful=True)

    def after_set(params: Sequence[Any]) -> None:      # the whole call was accepted
        changed = set()
        for prm in params:
            if prm.name in spec:
                setattr(values, prm.name.replace('.', '_'), spec[prm.name].check(prm.name,
                                                                                 prm.value))
                changed.add(prm.name)
        if changed and on_change is not None:
            on_change(changed)

    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(after_set)
    return values


def _override_value(node: Node, name: str) -> Any:
    """The value given for ``name`` on the command line or in a params file, if any."""
    override = node._parameter_overrides.get(name)  # noqa: SLF001 - only for the message
    if override is None:
        return None
    msg = override.to_parameter_msg().value
    return {
        ParameterType.PARAMETER_BOOL: msg.bool_value,
        ParameterType.PARAMETER_INTEGER: msg.integer_value,
        ParameterType.PARAMETER_DOUBLE: msg.double_value,
        ParameterType.PARAMETER_STRING: msg.string_value,
        ParameterType.PARAMETER_BOOL_ARRAY: list(msg.bool_array_value),
        ParameterType.PARAMETER_INTEGER_ARRAY: list(msg.integer_array_value),
        ParameterType.PARAMETER_DOUBLE_ARRAY: list(msg.double_array_value),
        ParameterType.PARAMETER_STRING_ARRAY: list(msg.string_array_value),
    }.get(msg.type)


def plugin(spec: str, name: str) -> Any:
    """The object a ``module:attribute`` parameter names (a plug-in, as pluginlib's class
    names are parameters in ros2_control); a ParameterError naming ``name`` if it is not
    importable."""
    module, _, attr = str(spec).partition(':')
    if module and attr:
        try:
            return getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError):
            pass
    raise ParameterError(name, spec, 'module:attribute of an installed module')
