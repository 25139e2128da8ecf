"""Type stubs of the stride package (native module stride._stride)."""

from typing import Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import bhop as bhop
from . import slip as slip

Apex = Sequence[float]
Model = Literal["bhop", "slip"]
Planner = Literal["static", "online"]
Frontier = Literal["viable", "optimistic"]
OnlineOrder = Literal["robust", "strides"]
PickBest = Literal["robust", "safety", "depth", "blend"]
TerrainLike = Union["Terrain", str]

FAILURE_NAMES: Tuple[Optional[str], ...]

class Error(Exception): ...
class InvalidInput(Error, ValueError): ...

class Terrain:
    def __init__(
        self, regions: Sequence[Tuple[float, float, float]], *, name: Optional[str] = None
    ) -> None: ...
    @staticmethod
    def load(name_or_path: str) -> "Terrain": ...
    @property
    def regions(self) -> npt.NDArray[np.float64]: ...
    @property
    def span(self) -> Tuple[float, float]: ...
    @property
    def name(self) -> str: ...
    def height_at(self, y: float) -> Optional[float]: ...
    def default_goal(self) -> Tuple[float, float, float]: ...
    def to_json(self) -> str: ...
    def __len__(self) -> int: ...

def course(length: float = 100.0, seed: int = 1, difficulty: float = 0.5) -> Terrain: ...

class Policy:
    @property
    def id(self) -> int: ...
    @property
    def rank(self) -> int: ...
    @property
    def goal(self) -> Tuple[float, float, float]: ...
    @property
    def segment(self) -> Tuple[float, float]: ...
    @property
    def segment_index(self) -> int: ...
    @property
    def template(self) -> int: ...
    @property
    def is_goal_policy(self) -> bool: ...

class Plan:
    def __init__(
        self,
        terrain: TerrainLike,
        goal: Optional[Apex] = None,
        *,
        pick_best: PickBest = "robust",
        depth_weight: float = 0.02,
        disturbance: Apex = (0.1, 0.05, 0.15),
        body_radius: float = 0.1,
        collision_pruning: bool = True,
        min_goal_margin: float = 0.01,
        goal_box: float = 0.05,
        wind_bound: float = 0.2,
        all_pairs: bool = False,
    ) -> None: ...
    @property
    def goal(self) -> Tuple[float, float, float]: ...
    @property
    def terrain_name(self) -> str: ...
    @property
    def segments(self) -> int: ...
    @property
    def situated(self) -> int: ...
    @property
    def instantiated(self) -> int: ...
    @property
    def goal_policies(self) -> int: ...
    @property
    def edges(self) -> int: ...
    @property
    def deployed(self) -> int: ...
    def stats(self) -> dict: ...
    def select(self, apex: Apex, recovery: float = 0.0) -> Optional[Policy]: ...
    def control(
        self, apex: Apex, model: Model = "bhop", recovery: float = 0.0
    ) -> Optional[Tuple[Policy, npt.NDArray[np.float64]]]: ...
    def policies(self) -> np.ndarray: ...

class RunResult:
    @property
    def reached_goal(self) -> bool: ...
    @property
    def failure(self) -> Optional[str]: ...
    @property
    def failure_detail(self) -> Optional[str]: ...
    @property
    def failure_at(self) -> Optional[Tuple[float, float]]: ...
    @property
    def steps(self) -> int: ...
    @property
    def final_error(self) -> Optional[float]: ...
    @property
    def goal(self) -> Tuple[float, float, float]: ...
    @property
    def apexes(self) -> npt.NDArray[np.float64]: ...
    @property
    def controls(self) -> npt.NDArray[np.float64]: ...
    @property
    def goals(self) -> npt.NDArray[np.float64]: ...
    @property
    def policies(self) -> npt.NDArray[np.uint64]: ...
    @property
    def footholds(self) -> npt.NDArray[np.float64]: ...
    @property
    def wind_estimates(self) -> npt.NDArray[np.float64]: ...
    @property
    def path(self) -> npt.NDArray[np.float64]: ...
    @property
    def updates(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def planner_error(self) -> Optional[str]: ...

def run(
    plan_or_terrain: Union[Plan, TerrainLike, None] = None,
    start: Apex = (0.3, 1.5, 0.5),
    *,
    goal: Optional[Apex] = None,
    model: Model = "bhop",
    planner: Planner = "static",
    range: float = 3.0,
    sensor_behind: float = 0.5,
    keep_behind: float = 1.0,
    frontier: Frontier = "viable",
    wall_unsensed: bool = False,
    online_order: OnlineOrder = "robust",
    wind: float = 0.0,
    sensor_noise: Optional[Tuple[float, float]] = None,
    ground_noise: float = 0.0,
    slip_limits: Optional[Tuple[float, float, float, float]] = None,
    seed: int = 1,
    stream: int = 0,
    max_steps: int = 200,
    recovery: float = 0.1,
    compensation: float = 0.0,
    goal_tolerance: float = 0.05,
    predict: bool = True,
    feel_ground: bool = True,
) -> RunResult: ...

class SweepResult:
    @property
    def starts(self) -> npt.NDArray[np.float64]: ...
    @property
    def index(self) -> npt.NDArray[np.int64]: ...
    @property
    def reached(self) -> npt.NDArray[np.bool_]: ...
    @property
    def steps(self) -> npt.NDArray[np.int64]: ...
    @property
    def failure(self) -> npt.NDArray[np.uint8]: ...
    @property
    def final_error(self) -> npt.NDArray[np.float64]: ...
    @property
    def success_rate(self) -> float: ...
    @property
    def runs(self) -> int: ...
    @property
    def grid_points(self) -> int: ...
    @property
    def initial_conditions(self) -> int: ...
    @property
    def domain_points(self) -> int: ...
    @property
    def mean_steps(self) -> float: ...
    @property
    def cell(self) -> Tuple[float, float]: ...
    @property
    def shard(self) -> Optional[Tuple[int, int]]: ...
    @property
    def failures(self) -> dict: ...
    @property
    def seconds(self) -> float: ...
    def to_json(self) -> str: ...

def sweep(
    plan_or_terrain: Union[Plan, TerrainLike, None] = None,
    *,
    goal: Optional[Apex] = None,
    model: Model = "bhop",
    planner: Planner = "static",
    range: float = 3.0,
    sensor_behind: float = 0.5,
    keep_behind: float = 1.0,
    frontier: Frontier = "viable",
    wall_unsensed: bool = False,
    online_order: OnlineOrder = "robust",
    wind: float = 0.0,
    sensor_noise: Optional[Tuple[float, float]] = None,
    ground_noise: float = 0.0,
    slip_limits: Optional[Tuple[float, float, float, float]] = None,
    seed: int = 1,
    max_steps: int = 200,
    recovery: float = 0.1,
    compensation: float = 0.0,
    goal_tolerance: float = 0.05,
    predict: bool = True,
    feel_ground: bool = True,
    ydot0: float = 0.5,
    spacing: Tuple[float, float] = (0.05, 0.05),
    y: Optional[Tuple[float, float]] = None,
    z: Optional[Tuple[float, float]] = None,
    n: Optional[Tuple[int, int]] = None,
    shard: Optional[Tuple[int, int]] = None,
    progress: bool = False,
) -> SweepResult: ...

class OnlinePlanner:
    def __init__(
        self,
        goal: Apex,
        *,
        pick_best: PickBest = "robust",
        depth_weight: float = 0.02,
        disturbance: Apex = (0.1, 0.05, 0.15),
        body_radius: float = 0.1,
        collision_pruning: bool = True,
        min_goal_margin: float = 0.01,
        goal_box: float = 0.05,
        keep_behind: float = 1.0,
        frontier: Frontier = "viable",
        wall_unsensed: bool = False,
        online_order: OnlineOrder = "robust",
    ) -> None: ...
    def patch(
        self,
        regions: Sequence[Tuple[float, float, float]],
        window: Tuple[float, float],
        stamp: int,
    ) -> dict: ...
    def apex(self, state: Apex) -> dict: ...
    def update_at(
        self,
        regions: Sequence[Tuple[float, float, float]],
        window: Tuple[float, float],
        stamp: int,
        state: Apex,
    ) -> dict: ...
    def set_goal(self, goal: Apex) -> dict: ...
    def select(self, apex: Apex, recovery: float = 0.0) -> Optional[Policy]: ...
    def policies(self) -> np.ndarray: ...
    @property
    def version(self) -> int: ...
    @property
    def live_policies(self) -> int: ...
    @property
    def goal(self) -> Tuple[float, float, float]: ...
    def stats(self) -> dict: ...
