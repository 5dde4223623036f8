# Type stubs of the graspmap package (docs/python.md).
import os
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, os.PathLike]
Target = Union[PathLike, npt.NDArray[np.bool_], npt.NDArray[np.floating]]
Metric = Union[int, str, Sequence[Union[int, str]]]
Settings = Union[Dict[str, Any], Sequence[str], None]

class Gripper:
    def __init__(self, preset: Optional[str] = ..., *, file: Optional[PathLike] = ..., name: Optional[str] = ...,
                 width: Optional[float] = ..., depth: Optional[float] = ..., thickness: Optional[float] = ...,
                 body: Sequence[Tuple[Sequence[float], Sequence[float]]] = ...) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def width(self) -> float: ...
    @property
    def depth(self) -> float: ...
    @property
    def thickness(self) -> float: ...
    def body(self, leaf: float) -> npt.NDArray[np.float64]: ...

class Grasps:
    rank: npt.NDArray[np.uint32]
    score: npt.NDArray[np.float64]
    voxel: npt.NDArray[np.int32]
    pose: npt.NDArray[np.float64]
    quaternion: npt.NDArray[np.float64]
    roll: npt.NDArray[np.float64]
    roll_index: npt.NDArray[np.uint32]
    terms: Dict[str, npt.NDArray[np.uint32]]
    com_distance: npt.NDArray[np.float64]
    def __len__(self) -> int: ...

class MetricMap:
    name: str
    id: int
    params: Dict[str, float]
    scores: npt.NDArray[np.float64]
    map: npt.NDArray[np.float64]
    best_roll: npt.NDArray[np.uint8]
    fragile: Optional[npt.NDArray[np.bool_]]
    grasps: Grasps

class Plan:
    voxels: npt.NDArray[np.int32]
    centres: npt.NDArray[np.float64]
    normals: npt.NDArray[np.float64]
    metrics: List[MetricMap]
    info: Dict[str, Any]
    @property
    def scores(self) -> npt.NDArray[np.float64]: ...
    @property
    def map(self) -> npt.NDArray[np.float64]: ...
    @property
    def best_roll(self) -> npt.NDArray[np.uint8]: ...
    @property
    def grasps(self) -> Grasps: ...
    def metric(self, name: Union[str, int]) -> MetricMap: ...
    def save(self, folder: PathLike, formats: Union[str, Sequence[str], None] = ...) -> List[str]: ...

class Local(Plan): ...

class Occupancy(NamedTuple):
    array: npt.NDArray[np.bool_]
    leaf: float
    origin: Tuple[float, float, float]

def plan(target: Target, gripper: Union[str, PathLike, Gripper] = ..., metric: Metric = ...,
         leaf: Optional[float] = ..., rolls: int = ..., threads: int = ..., layout: str = ..., backend: str = ...,
         standoff: float = ..., roi: Optional[Sequence[float]] = ..., params: Settings = ..., top: int = ...,
         nms_radius: Optional[float] = ..., normal_radius: int = ..., origin: Optional[Sequence[float]] = ...,
         reader_options: Settings = ..., fragile: Optional[Sequence[str]] = ..., mass: Optional[float] = ...,
         density: float = ..., plugin_dirs: Optional[Sequence[PathLike]] = ...,
         calibration: Optional[PathLike] = ...,
         progress: Optional[Callable[[int, int], None]] = ...) -> Plan: ...
def local(target: Target, at: Sequence[float], gripper: Union[str, PathLike, Gripper] = ..., metric: Metric = ...,
          leaf: Optional[float] = ..., rolls: int = ..., threads: int = ..., backend: str = ...,
          standoff: float = ..., params: Settings = ..., normal_radius: int = ...,
          origin: Optional[Sequence[float]] = ..., reader_options: Settings = ..., mass: Optional[float] = ...,
          density: float = ..., plugin_dirs: Optional[Sequence[PathLike]] = ...) -> Local: ...
def voxelize(target: Target, leaf: Optional[float] = ..., reader_options: Settings = ...,
             gripper: Union[str, PathLike, Gripper] = ..., plugin_dirs: Optional[Sequence[PathLike]] = ...) -> Occupancy: ...
def grippers() -> List[Dict[str, Any]]: ...
def metrics(plugin_dirs: Optional[Sequence[PathLike]] = ...) -> List[Dict[str, Any]]: ...

class Trials:
    voxel: npt.NDArray[np.int32]
    roll_index: npt.NDArray[np.uint32]
    pose: npt.NDArray[np.float64]
    metrics: List[str]
    scores: npt.NDArray[np.float64]
    success: npt.NDArray[np.bool_]
    failure: List[Optional[str]]
    held: npt.NDArray[np.float64]
    seconds: float
    threads: int
    def __len__(self) -> int: ...
    def save(self, folder: PathLike) -> List[str]: ...

def simulate(target: Target, candidates: PathLike = ..., seed: int = ..., trial_params: Settings = ...,
             gripper: Union[str, PathLike, Gripper] = ..., metric: Metric = ..., leaf: Optional[float] = ...,
             rolls: int = ..., threads: int = ..., standoff: float = ..., params: Settings = ..., top: int = ...,
             normal_radius: int = ..., origin: Optional[Sequence[float]] = ..., reader_options: Settings = ...,
             mass: Optional[float] = ..., density: float = ...,
             plugin_dirs: Optional[Sequence[PathLike]] = ...) -> Trials: ...
