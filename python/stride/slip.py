"""The spring-loaded inverted pendulum (SLIP, Section IV-A): deadbeat control (12)-(16) and the apex return map (11)."""

from ._stride import slip_deadbeat as deadbeat
from ._stride import slip_return_map as return_map

__all__ = ["deadbeat", "return_map"]
