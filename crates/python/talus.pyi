"""talus: Non-Smooth Contact Dynamics of dry and wet granular piles, in 2D and 3D.

Lengths in metres, times in seconds, forces in newtons; vectors have `dim` components (the
height along y in 2D, along z in 3D). The docstrings of the module itself (`help(talus)`)
say more.
"""

import os
import pathlib
from collections.abc import Iterator, Sequence
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

__version__: str

_Path = str | os.PathLike[str]
_Colour = Literal["layer", "speed", "force", "bridges", "coordination"]
_View = Literal["perspective", "cut", "side", "top"]
Arrays = dict[str, npt.NDArray[Any]]

class ScenarioError(ValueError):
    """A scenario that cannot be read or built: the message names the file, the key's full
    path and its line, as the command line's does."""

class RunError(RuntimeError):
    """A run that cannot go on (a deposit that does not settle, a broken checkpoint, a run
    folder that holds an earlier run, an output that cannot be written, an internal
    error)."""

class Scenario:
    """A scenario file (TOML), every key checked as `talus run` checks it."""

    @staticmethod
    def load(path: _Path) -> Scenario:
        """Reads the scenario file at `path`."""
    @staticmethod
    def from_toml(text: str, name: str = "<string>") -> Scenario:
        """Parses a scenario's TOML text; `name` stands for the file in errors."""
    def set(self, key: str, value: Any) -> None:
        """Sets the dotted key `key` (as `talus sweep --set`: `"solver.displacement_tol"`,
        `"friction.0.mu"`, the aliases `"mu"` and `"mu_r"`) to `value`."""
    def get(self, key: str) -> Any:
        """The value at the dotted key `key`; `KeyError` where the file has none."""
    def to_toml(self) -> str:
        """The scenario as TOML text, for a file `talus run` runs."""
    def copy(self) -> Scenario: ...
    def __copy__(self) -> Scenario: ...
    def __deepcopy__(self, memo: Any) -> Scenario: ...
    @property
    def dim(self) -> Literal[2, 3]: ...
    @property
    def path(self) -> pathlib.Path: ...

class Simulation:
    """A scenario's simulation, stepped as `talus run` steps it (the same final state, bit for
    bit). Steps run with the GIL released; Ctrl-C stops a call at the end of a step, the state
    intact."""

    def __init__(self, scenario: Scenario | _Path, threads: int | None = None) -> None: ...
    @staticmethod
    def resume(path: _Path, threads: int | None = None) -> Simulation:
        """Goes on from a folder with `checkpoint.bin` and `scenario.toml` (`save_checkpoint`'s
        or a `talus run` folder), or from a checkpoint file with `scenario.toml` beside it."""
    def settle(self, progress: bool = True) -> dict[str, float] | None:
        """Settles the deposit where the scenario has a `[settle]` table; how it settled."""
    def step(self, n: int = 1, progress: bool = False) -> None:
        """Runs `n` time steps (after the settling, where it has not happened)."""
    def run(self, until: float | None = None, progress: bool = True) -> None:
        """Runs to the time `until` (s; None: the scenario's duration)."""
    @property
    def time(self) -> float:
        """Simulated time (s)."""
    @property
    def steps(self) -> int:
        """Time steps done."""
    @property
    def settling(self) -> bool:
        """Whether the deposit has yet to settle."""
    @property
    def dim(self) -> Literal[2, 3]: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def grain_count(self) -> int: ...
    @property
    def state_hash(self) -> str:
        """`summary.json`'s `final.state_hash` of the state now."""
    @property
    def stats(self) -> dict[str, float | int | bool]:
        """The last step's `contacts`, `active_contacts`, `sweeps`, `residual`, `converged`,
        `max_overlap_m`, `kinetic_energy_j`, `bridges`."""
    def grains(self) -> Arrays:
        """`id`, `position` (n x dim), `velocity`, `angular_velocity` (n in 2D, n x 3 in
        3D), `radius`, `mass`, `wet`, `origin`, `fixed`."""
    def contacts(self) -> Arrays:
        """The force-carrying contacts of the last step: `i`, `j`, `wall`, `point`,
        `normal`, `normal_force`, `tangential_force`."""
    def bridges(self) -> Arrays:
        """`i`, `j`, `wall`, `volume`, `rupture_distance`, `formed_at`."""
    def walls(self) -> dict[str, Any]:
        """`id`, `position`, `velocity`, `angular_velocity`, `outline` (a list of k x 2 x dim
        arrays)."""
    def set_grains(
        self,
        ids: npt.ArrayLike,
        velocity: npt.ArrayLike | None = None,
        angular_velocity: npt.ArrayLike | None = None,
        fixed: npt.ArrayLike | bool | None = None,
    ) -> None:
        """Sets the grains of `ids` between steps; `ValueError` for bad ids or shapes."""
    def measure(self) -> dict[str, float]:
        """The observables of a `series.csv` row, now."""
    def summary(self) -> dict[str, Any]:
        """What `summary.json` holds for the simulation so far."""
    def frame(
        self,
        width: int = 1280,
        height: int = 720,
        colour: _Colour = "layer",
        view: _View = "perspective",
        force_scale: float | None = None,
    ) -> npt.NDArray[np.uint8]:
        """The state drawn as `talus run` draws it: a height x width x 4 RGBA array."""
    def save_frame(
        self,
        path: _Path,
        width: int = 1280,
        height: int = 720,
        colour: _Colour = "layer",
        view: _View = "perspective",
        force_scale: float | None = None,
    ) -> None:
        """Writes `frame(...)` as a PNG file."""
    def save_checkpoint(self, path: _Path) -> None:
        """Saves the whole state into the folder `path` (`checkpoint.bin`, `scenario.toml`)."""

class Snapshots(Sequence[Arrays]):
    """A run's stored states, each read from its file when asked for."""

    def __len__(self) -> int: ...
    def __getitem__(self, index: int) -> Arrays: ...  # type: ignore[override]
    def __iter__(self) -> Iterator[Arrays]: ...
    @property
    def paths(self) -> list[pathlib.Path]: ...

class Run:
    """A run folder, as `read_run` reads it."""

    @property
    def folder(self) -> pathlib.Path: ...
    @property
    def series(self) -> dict[str, npt.NDArray[np.float64]]:
        """`series.csv` as numpy columns."""
    @property
    def summary(self) -> dict[str, Any] | None:
        """`summary.json`, None where the run has none."""
    @property
    def scenario(self) -> Scenario: ...
    @property
    def snapshots(self) -> Snapshots:
        """Each a dict of `grains()`'s arrays plus `time`, `step`, `contacts`, `bridges` and
        `walls`."""

def run(
    path: _Path,
    out: _Path | None = None,
    threads: int | None = None,
    *,
    render: bool = True,
    force: bool = False,
) -> Run:
    """`talus run` of the scenario file `path` into the run folder `out` (None:
    `runs/<name>`); returns it, read."""

def read_run(folder: _Path) -> Run:
    """Reads a run folder of `talus run`: its series, summary, scenario and snapshots."""
