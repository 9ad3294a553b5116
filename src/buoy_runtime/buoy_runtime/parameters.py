"""
Parameters of the buoy's nodes: declared with descriptors and ranges, checked, named in errors.

A node lists its parameters as :class:`Spec` objects made by :func:`floating`,
:func:`integer`, :func:`text`, :func:`flag`, :func:`floating_list` or :func:`text_list`, and
declares them with :func:`declare`. rclpy enforces the descriptor (type, range, read-only)
on the launch overrides and on every later ``ros2 param set``; what a range cannot say (one
value below another, a value from a list) the node checks and raises :class:`ParameterError`,
whose message names the parameter.
"""
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType)
from rclpy.parameter import Parameter


class ParameterError(ValueError):
    """A parameter value a node cannot use; the message names the parameter."""

    def __init__(self, name: str, problem: str):
        super().__init__(f"parameter '{name}' {problem}")
        self.name = name
        self.problem = problem


@dataclass(frozen=True)
class Spec:
    """One parameter: its name, default value and descriptor."""

    name: str
    default: Any
    descriptor: ParameterDescriptor

    @property
    def read_only(self) -> bool:
        """Whether the parameter can only be set at start-up (launch, --ros-args)."""
        return self.descriptor.read_only


def floating(name: str, default: float, description: str, low: float, high: float,
             read_only: bool = False) -> Spec:
    """Specify a double parameter in [low, high]."""
    return Spec(name, float(default), ParameterDescriptor(
        name=name, type=ParameterType.PARAMETER_DOUBLE, description=description,
        read_only=read_only,
        floating_point_range=[FloatingPointRange(from_value=float(low), to_value=float(high))]))


def integer(name: str, default: int, description: str, low: int, high: int,
            read_only: bool = False) -> Spec:
    """Specify an integer parameter in [low, high]."""
    return Spec(name, int(default), ParameterDescriptor(
        name=name, type=ParameterType.PARAMETER_INTEGER, description=description,
        read_only=read_only,
        integer_range=[IntegerRange(from_value=int(low), to_value=int(high), step=1)]))


def text(name: str, default: str, description: str, read_only: bool = False) -> Spec:
    """Specify a string parameter."""
    return Spec(name, str(default), ParameterDescriptor(
        name=name, type=ParameterType.PARAMETER_STRING, description=description,
        read_only=read_only))


def flag(name: str, default: bool, description: str, read_only: bool = False) -> Spec:
    """Specify a boolean parameter."""
    return Spec(name, bool(default), ParameterDescriptor(
        name=name, type=ParameterType.PARAMETER_BOOL, description=description,
        read_only=read_only))


def floating_list(name: str, default, description: str, read_only: bool = False) -> Spec:
    """Specify a double-array parameter."""
    return Spec(name, [float(item) for item in default], ParameterDescriptor(
        name=name, type=ParameterType.PARAMETER_DOUBLE_ARRAY, description=description,
        read_only=read_only))


def text_list(name: str, default, description: str, read_only: bool = False) -> Spec:
    """Specify a string-array parameter."""
    return Spec(name, [str(item) for item in default], ParameterDescriptor(
        name=name, type=ParameterType.PARAMETER_STRING_ARRAY, description=description,
        read_only=read_only))


def declare(node, specs) -> dict:
    """
    Declare every spec on ``node``; return {name: value} (overrides applied).

    A launch override of the wrong type or outside the range raises rclpy's
    ParameterException, which names the parameter (the runtime exits with status 2).
    """
    values = {}
    for spec in specs:
        if spec.default == []:
            # rclpy infers a byte array from [], so an empty list is declared by type
            # and reads as unset (the default) until an override or a set gives it a value.
            declared = node.declare_parameter(
                spec.name, Parameter.Type(spec.descriptor.type), spec.descriptor)
            values[spec.name] = [] if declared.value is None else declared.value
        else:
            values[spec.name] = node.declare_parameter(
                spec.name, spec.default, spec.descriptor).value
    return values


def require(condition: bool, name: str, problem: str) -> None:
    """Raise ParameterError(name, problem) unless ``condition``."""
    if not condition:
        raise ParameterError(name, problem)
