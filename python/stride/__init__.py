"""stride: reactive footstep planning and control of a planar hopper on rough terrain.

Arslan & Saranli, "Reactive planning and sensor-based control of a rough-terrain
hopper", IEEE T-RO 2012, from Python: plan a terrain (``Plan``), run the hopper
(``run``), sweep a domain of attraction (``sweep``), and stream terrain into an
in-process online planner (``OnlinePlanner``). Results are numpy arrays; every
function takes the ``stride`` CLI's options as keyword arguments with its defaults
and gives the CLI's results for the same arguments.

Errors: ``stride.Error`` is the base of every error raised; bad input raises
``stride.InvalidInput``, which is also a ``ValueError``, with the Rust error's
message.
"""

from . import bhop, slip
from ._stride import (
    FAILURE_NAMES,
    Error,
    InvalidInput,
    OnlinePlanner,
    Plan,
    Policy,
    RunResult,
    SweepResult,
    Terrain,
    course,
    run,
    sweep,
)

__all__ = [
    "FAILURE_NAMES",
    "Error",
    "InvalidInput",
    "OnlinePlanner",
    "Plan",
    "Policy",
    "RunResult",
    "SweepResult",
    "Terrain",
    "bhop",
    "course",
    "run",
    "slip",
    "sweep",
]
