"""Reader of shearcell trajectory files (H5MD 1.1 layout of the design's trajectory.md).

numpy and h5py are imported when a file is opened, not when the package is imported,
so the HTTP client keeps working on interpreters without them (the pyenv ``python3``
first on PATH cannot see Debian's modules). Readers tolerate ragged tails: a file
copied while its writer was appending can hold one more ``step`` than ``value`` (or the
reverse), so every element is cut to its shortest dataset.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, Iterator, List, Optional, Tuple, Union

from .errors import ShearcellError

__all__ = [
    "MissingDependency",
    "Trajectory",
    "Frame",
    "Contacts",
    "Series",
    "open_trajectory",
    "require_numpy_h5py",
    "FREE",
    "BOTTOM_WALL",
    "TOP_WALL",
]

FREE, BOTTOM_WALL, TOP_WALL = 0, 1, 2

PARTICLES = "/particles/discs"
PER_FRAME_FIELDS = ("position", "velocity", "angle", "angular_velocity", "force", "torque")

_HINT = "install the Debian package {pkg} and run with /usr/bin/python3"


class MissingDependency(ShearcellError, ImportError):
    """An optional module (numpy, h5py, matplotlib) is not importable here."""


def require_numpy_h5py() -> Tuple[Any, Any]:
    """Import numpy and h5py, or explain which Debian packages provide them."""
    try:
        import numpy
        import h5py
    except ImportError as exc:
        raise MissingDependency(
            f"reading trajectories needs numpy and h5py ({exc}): "
            + _HINT.format(pkg="python3-h5py (and python3-numpy)")
        ) from exc
    return numpy, h5py


def _text(value: Any) -> str:
    """HDF5 string attributes come back as str, bytes or 0-d/1-element arrays."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, list) and len(value) == 1:
        value = value[0]
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    return str(value)


@dataclass
class Series:
    """A time-dependent element: ``value[i]`` was sampled at ``step[i]``/``time[i]``."""

    step: Any
    time: Any
    value: Any

    def __len__(self) -> int:
        return len(self.step)


@dataclass
class Contacts:
    """The contacts of one frame; ``pair`` rows index the particle arrays."""

    step: int
    time: float
    pair: Any
    normal_force: Any
    tangential_force: Optional[Any] = None
    rolling_torque: Optional[Any] = None
    sliding: Optional[Any] = None

    def __len__(self) -> int:
        return len(self.pair)


@dataclass
class Frame:
    """One stored frame; fields the scene did not ask for are None."""

    index: int
    step: int
    time: float
    position: Any
    velocity: Optional[Any]
    angle: Optional[Any]
    angular_velocity: Optional[Any]
    force: Optional[Any]
    torque: Optional[Any]
    radius: Any
    kind: Any
    box: Optional[Any]  # [L_x, L_y]
    lees_edwards_offset: float
    boundary: List[str]
    contacts: Optional[Contacts]

    @property
    def free(self) -> Any:
        """Mask of free discs (kind 0); wall discs are 1 (bottom) and 2 (top)."""
        return self.kind == FREE


class Trajectory:
    """An open trajectory file; use as a context manager or call ``close()``."""

    def __init__(self, path: Union[str, "os.PathLike[str]"]) -> None:
        self.np, h5py = require_numpy_h5py()
        self.path = os.fspath(path)
        try:
            self._file = h5py.File(self.path, "r")
        except OSError as exc:
            raise ShearcellError(f"cannot open trajectory {self.path}: {exc}") from exc
        if PARTICLES not in self._file:
            self._file.close()
            raise ShearcellError(f"{self.path} is not a shearcell trajectory: no {PARTICLES} group")
        self._disc = self._file[PARTICLES]
        self._obs_cache: Dict[str, Series] = {}

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> "Trajectory":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Trajectory({self.path!r}, discs={self.n_discs}, frames={self.n_frames})"

    # --- metadata ---------------------------------------------------------------------

    @property
    def h5(self) -> Any:
        """The underlying h5py.File, for anything this reader does not wrap."""
        return self._file

    @property
    def parameters(self) -> Dict[str, Any]:
        """The attributes of /parameters (scene text, seed, dt, t_c, version, build flags)."""
        if "parameters" not in self._file:
            return {}
        out: Dict[str, Any] = {}
        for key, value in self._file["parameters"].attrs.items():
            if isinstance(value, (bytes, str)) or getattr(value, "dtype", None) is not None and value.dtype.kind in "SOU":
                out[key] = _text(value)
            elif hasattr(value, "tolist"):
                out[key] = value.tolist()
            else:
                out[key] = value
        return out

    @property
    def scene(self) -> Optional[Dict[str, Any]]:
        """The submitted scene, parsed from /parameters (None when absent)."""
        text = self.parameters.get("scene")
        if not text:
            return None
        try:
            return json.loads(text)
        except ValueError:
            return None

    @property
    def creator(self) -> Dict[str, str]:
        group = self._file.get("h5md/creator")
        return {k: _text(v) for k, v in group.attrs.items()} if group is not None else {}

    @property
    def boundary(self) -> List[str]:
        value = self._disc["box"].attrs.get("boundary") if "box" in self._disc else None
        if value is None:
            return []
        return [_text(v) for v in (value.tolist() if hasattr(value, "tolist") else value)]

    # --- time-independent per-disc data --------------------------------------------------

    def _static(self, name: str) -> Any:
        return self._disc[name][()] if name in self._disc else None

    @property
    def radius(self) -> Any:
        return self._static("radius")

    @property
    def mass(self) -> Any:
        return self._static("mass")

    @property
    def ids(self) -> Any:
        return self._static("id")

    @property
    def kind(self) -> Any:
        return self._static("kind")

    @property
    def n_discs(self) -> int:
        radius = self.radius
        return 0 if radius is None else int(len(radius))

    # --- frames -----------------------------------------------------------------------

    def _element_length(self, group: Any) -> int:
        lengths = [len(group[k]) for k in ("step", "time", "value") if k in group]
        return min(lengths) if lengths else 0

    @property
    def fields(self) -> List[str]:
        """Per-frame fields present in the file."""
        return [f for f in PER_FRAME_FIELDS if f in self._disc]

    @property
    def n_frames(self) -> int:
        present = [self._element_length(self._disc[f]) for f in self.fields]
        return min(present) if present else 0

    def _clock(self) -> Any:
        for name in self.fields:
            group = self._disc[name]
            if "step" in group:
                return group
        raise ShearcellError(f"{self.path}: no per-frame field with a step dataset")

    @property
    def steps(self) -> Any:
        return self._clock()["step"][: self.n_frames]

    @property
    def times(self) -> Any:
        clock = self._clock()
        return clock["time"][: self.n_frames] if "time" in clock else None

    def field(self, name: str, frame: Optional[int] = None) -> Optional[Any]:
        """``value`` of a per-frame field, all frames [T, N, ...] or one frame; None if absent."""
        if name not in self._disc or "value" not in self._disc[name]:
            return None
        n = self.n_frames
        if frame is None:
            return self._disc[name]["value"][:n]
        return self._disc[name]["value"][self._index(frame)]

    def _index(self, frame: int) -> int:
        n = self.n_frames
        k = frame + n if frame < 0 else frame
        if not 0 <= k < n:
            raise IndexError(f"frame {frame} out of range: {self.path} holds {n} frames")
        return k

    def _at_step(self, group: Any, step: int) -> Optional[Any]:
        """The value of a time-dependent element in force at ``step`` (last sample <= step)."""
        n = self._element_length(group)
        if n == 0:
            return None
        steps = group["step"][:n]
        i = int(self.np.searchsorted(steps, step, side="right")) - 1
        return group["value"][max(i, 0)]

    def box(self, frame: int = -1) -> Optional[Any]:
        """[L_x, L_y] at a frame (fixed edges or the time-dependent edges group)."""
        if "box" not in self._disc or "edges" not in self._disc["box"]:
            return None
        edges = self._disc["box"]["edges"]
        if hasattr(edges, "keys"):
            value = self._at_step(edges, int(self.steps[self._index(frame)]))
        else:
            value = edges[()]
        return None if value is None else self.np.asarray(value, dtype=float)

    def lees_edwards_offset(self, frame: int = -1) -> float:
        """The Lees–Edwards image offset at a frame (0 without Lees–Edwards)."""
        if "box" not in self._disc or "offset" not in self._disc["box"]:
            return 0.0
        offset = self._disc["box"]["offset"]
        if not hasattr(offset, "keys"):
            return float(offset[()])
        value = self._at_step(offset, int(self.steps[self._index(frame)]))
        return 0.0 if value is None else float(value)

    def frame(self, frame: int = -1) -> Frame:
        k = self._index(frame)
        step = int(self.steps[k])
        times = self.times
        return Frame(
            index=k,
            step=step,
            time=float(times[k]) if times is not None else float("nan"),
            position=self.field("position", k),
            velocity=self.field("velocity", k),
            angle=self.field("angle", k),
            angular_velocity=self.field("angular_velocity", k),
            force=self.field("force", k),
            torque=self.field("torque", k),
            radius=self.radius,
            kind=self.kind,
            box=self.box(k),
            lees_edwards_offset=self.lees_edwards_offset(k),
            boundary=self.boundary,
            contacts=self.contacts_at_step(step),
        )

    def frames(self) -> Iterator[Frame]:
        for k in range(self.n_frames):
            yield self.frame(k)

    def __len__(self) -> int:
        return self.n_frames

    # --- observables ------------------------------------------------------------------

    @property
    def observable_names(self) -> List[str]:
        group = self._file.get("observables")
        return sorted(group.keys()) if group is not None else []

    def observable(self, name: str) -> Series:
        """One observable's time series (``value`` [T'] or [T'][2][2] for tensors)."""
        if name not in self._obs_cache:
            group = self._file.get(f"observables/{name}")
            if group is None:
                raise KeyError(f"{self.path} has no observable {name!r}; it has {self.observable_names}")
            n = self._element_length(group)
            self._obs_cache[name] = Series(
                step=group["step"][:n] if "step" in group else self.np.arange(n),
                time=group["time"][:n] if "time" in group else None,
                value=group["value"][:n],
            )
        return self._obs_cache[name]

    @property
    def observables(self) -> Dict[str, Series]:
        return {name: self.observable(name) for name in self.observable_names}

    # --- contacts ---------------------------------------------------------------------

    @property
    def has_contacts(self) -> bool:
        return "contacts" in self._file and "offset" in self._file["contacts"]

    @property
    def n_contact_frames(self) -> int:
        if not self.has_contacts:
            return 0
        group = self._file["contacts"]
        return max(0, min(len(group["step"]), len(group["offset"]) - 1))

    def contacts(self, index: int) -> Contacts:
        """Contacts of the ``index``-th contact frame (CSR rows offset[k]:offset[k+1])."""
        n = self.n_contact_frames
        k = index + n if index < 0 else index
        if not 0 <= k < n:
            raise IndexError(f"contact frame {index} out of range: {self.path} holds {n}")
        group = self._file["contacts"]
        lo, hi = int(group["offset"][k]), int(group["offset"][k + 1])
        hi = min(hi, len(group["pair"]))

        def rows(name: str) -> Optional[Any]:
            return group[name][lo:hi] if name in group else None

        return Contacts(
            step=int(group["step"][k]),
            time=float(group["time"][k]) if "time" in group else float("nan"),
            pair=rows("pair"),
            normal_force=rows("normal_force"),
            tangential_force=rows("tangential_force"),
            rolling_torque=rows("rolling_torque"),
            sliding=rows("sliding"),
        )

    def contacts_at_step(self, step: int) -> Optional[Contacts]:
        """The contacts stored with the frame at ``step``, if contacts were stored then."""
        n = self.n_contact_frames
        if n == 0:
            return None
        steps = self._file["contacts"]["step"][:n]
        hits = self.np.nonzero(steps == step)[0]
        return self.contacts(int(hits[0])) if len(hits) else None


def open_trajectory(path: Union[str, "os.PathLike[str]"]) -> Trajectory:
    return Trajectory(path)
