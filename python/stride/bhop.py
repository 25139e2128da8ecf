"""The ball-hopper (BHop, Section IV-B): deadbeat control (25)-(29) and the apex return map (22)."""

from ._stride import bhop_deadbeat as deadbeat
from ._stride import bhop_return_map as return_map

__all__ = ["deadbeat", "return_map"]
