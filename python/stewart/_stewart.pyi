"""Type stubs of the native module (the Python half wraps these)."""

from os import PathLike
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str
FAILURE_NAMES: tuple[str, ...]

class Design:
    """A hexapod design: model 1 (6-6 variable struts) or model 2 (fixed
    struts on guideways). Lengths in the design's unit, angles in degrees."""

    @staticmethod
    def preset(name: str) -> Design:
        """A built-in design: ``table1``, ``table2``, ``table2-beta105`` or ``track``."""
    @staticmethod
    def from_yaml(source: Union[str, PathLike[str]]) -> Design:
        """A design file (a path, or a one-line string naming a file or
        ending in .yaml/.yml) or YAML text of the design-file schema."""
    @staticmethod
    def from_file(path: Union[str, PathLike[str]]) -> Design:
        """A design file."""
    @staticmethod
    def from_text(text: str) -> Design:
        """YAML text of the design-file schema."""
    @staticmethod
    def from_dict(fields: dict[str, Any]) -> Design:
        """A dict of design-file keys (values: numbers, lists, NumPy arrays)."""
    @staticmethod
    def explicit(platform_joints: npt.ArrayLike, **fields: Any) -> Design:
        """Explicit joints, (6, 3) each. Model 1: ``base_joints``, ``lmin``,
        ``lmax``; model 2: ``guideway_start``, ``guideway_end``, ``l``.
        Optional ``psi_deg`` (degrees; omitted: no joint limit), ``name`` and
        any other design-file key."""
    @property
    def name(self) -> str: ...
    @property
    def model(self) -> str:
        """``stewart`` (model 1) or ``guideway`` (model 2)."""
    @property
    def home_pose(self) -> list[float]:
        """[x, y, z, roll, pitch, yaw] of the home pose (degrees)."""
    def show(self) -> dict[str, Any]:
        """Joints, limits, home pose and joint axes (``stewart show --json``)."""

def lengths(
    design: Design,
    poses: npt.NDArray[np.float64],
    out: Optional[npt.NDArray[np.float64]] = None,
) -> npt.NDArray[np.float64]: ...
def ik(
    design: Design,
    poses: npt.NDArray[np.float64],
    strut_diameter: float = 0.0,
    condition: bool = False,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.bool_],
    npt.NDArray[np.uint8],
    npt.NDArray[np.float64],
]: ...
def statics(
    design: Design,
    poses: npt.NDArray[np.float64],
    speed_mm_s: Optional[float] = None,
    rate_deg_s: Optional[float] = None,
) -> dict[str, npt.NDArray[Any]]: ...
def fk(
    design: Design,
    lengths: npt.NDArray[np.float64],
    guess: Optional[list[float]] = None,
    formulation: Optional[str] = None,
    method: str = "nr",
    tol: Optional[float] = None,
    max_iter: Optional[int] = None,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.bool_],
    npt.NDArray[np.uint32],
    npt.NDArray[np.float64],
]: ...
def fk_all(
    design: Design,
    lengths: list[float],
    reference: Optional[list[float]] = None,
    method: str = "lengths",
) -> dict[str, Any]: ...
def workspace(
    design: Design, points: bool = False, settings: Optional[dict[str, Any]] = None
) -> dict[str, Any]: ...
def report(dir: str, out: Optional[str] = None) -> Path: ...
def run_study_file(
    path: str, out: Optional[str] = None, threads: Optional[int] = None, progress: bool = True
) -> tuple[Path, dict[str, Any]]: ...
