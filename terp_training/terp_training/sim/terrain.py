"""Seeded terrains of the paper's four scenario families (Sec. V), and terrains from files.

A `Terrain` is a height field: ``heights[i, j]`` [m] is the ground height at world
``x = origin[0] + j * resolution``, ``y = origin[1] + i * resolution`` (rows run along +y,
columns along +x). The same array is the physics collision shape (`world.HuskyWorld`) and the
ground-truth height lookup, so what the robot drives on and what "ground truth" means agree.

Families and their elevation gain (max - min height over the whole terrain):

=========  ==============  ===========================================================
family     gain [m]        what it is
=========  ==============  ===========================================================
low        0.4 .. 1.0      gentle rolling ground, with hazards (below)
medium     1.0 .. 2.0      hills, with hazards (below)
high       3.0 .. 4.5      steep hills whose flanks exceed the 30 deg stability limit
curb       0.2 .. 0.35     flat city ground with raised blocks and kerbs 0.18-0.30 m high,
                           taller than the Husky's 0.136 m chassis clearance
flat       0.0 .. 0.03     nearly flat ground (the DWA-RL obstacle env)
=========  ==============  ===========================================================

The gain is that of the ground (hills or city blocks; `TerrainParams.hazards` off). On low and
medium ground, `HAZARDS`
features a robot must go around are added on top, as the paper's scenarios have them: rocks
(domes), short walls, ditches and terraces with steep banks, each 0.3-1 m high or deep
(`HAZARD_HEIGHT_RANGE`), `HAZARD_COUNT_RANGE` of them per terrain. They are drawn after the hills
from the same generator, so a seed's hills are those of the terrains before hazards existed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage

from terp_training import core
from terp_training.params import Params, param

FAMILIES = ("low", "medium", "high", "curb", "flat")

# Elevation gain range [m] of each family, and the horizontal scale of its hills [m].
GAIN_RANGE = {
    "low": (0.4, 1.0),
    "medium": (1.0, 2.0),
    "high": (3.0, 4.5),
    "curb": (0.2, 0.35),
    "flat": (0.0, 0.03),
}
CURB_HEIGHT_RANGE = (0.18, 0.30)  # m, above the 0.136 m chassis clearance (docs/sources.md)
_HILL_SCALE = {"low": 4.0, "medium": 3.5, "high": 2.5}  # m, std of the smoothing kernel
HAZARDS = ("rock", "wall", "ditch", "terrace")  # features on low and medium ground
HAZARD_HEIGHT_RANGE = (0.3, 1.0)  # m, height of a rock, wall or terrace, depth of a ditch
HAZARD_COUNT_RANGE = (8, 14)  # features per 40 m x 40 m terrain (scaled by area)
_HAZARD_FAMILIES = ("low", "medium")
_CURB_ROUGHNESS = 0.02  # m, peak-to-peak of the ground between curbs
_FLAT_ROUGHNESS = 0.02  # m


class TerrainFileError(ValueError):
    """A terrain file that cannot be read as a finite 2-D height array."""


@dataclass(frozen=True)
class TerrainParams(Params):
    size: float = param(40.0, "m", 10.0, 400.0, "side of the square terrain")
    # 0.2 m keeps physics at ~90 control steps/s; 0.1 m costs ~40 % of that (measured here).
    resolution: float = param(0.2, "m", 0.02, 1.0, "spacing of height samples")
    hazards: bool = param(True, "", None, None, "add HAZARDS features to low and medium ground")


@dataclass(frozen=True)
class Terrain:
    """A height field in the world frame (see the module docstring for the indexing)."""

    heights: np.ndarray  # (rows, cols) float64 [m]
    resolution: float  # [m] between samples
    origin: tuple[float, float]  # world (x, y) [m] of sample (0, 0)
    family: str = "file"
    seed: int | None = None
    variant: int = 0  # > 0: a redrawn terrain of the same seed (Terrain.generate)
    # Results derived from the (read-only) heights, computed once: task sampling asks for the
    # same slope map and stable mask at every draw.
    _derived: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        h = np.asarray(self.heights, dtype=np.float64)
        if h.ndim != 2 or min(h.shape) < 8:
            raise ValueError(f"terrain heights must be 2-D and at least 8 x 8, got {h.shape}")
        if not np.all(np.isfinite(h)):
            raise ValueError("terrain heights must be finite")
        if not self.resolution > 0:
            raise ValueError(f"terrain resolution must be > 0 m, got {self.resolution}")
        h.setflags(write=False)
        object.__setattr__(self, "heights", h)

    # ---- geometry ---------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return self.heights.shape  # type: ignore[return-value]

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) [m] of the sampled area."""
        rows, cols = self.shape
        x0, y0 = self.origin
        return (x0, x0 + (cols - 1) * self.resolution, y0, y0 + (rows - 1) * self.resolution)

    @property
    def centre(self) -> tuple[float, float]:
        x_min, x_max, y_min, y_max = self.extent
        return ((x_min + x_max) / 2, (y_min + y_max) / 2)

    @property
    def elevation_gain(self) -> float:
        """max - min height [m]: how the paper's families are told apart."""
        return float(self.heights.max() - self.heights.min())

    def contains(self, x, y, margin: float = 0.0):
        """True where (x, y) [m] lies at least `margin` [m] inside the sampled area."""
        x_min, x_max, y_min, y_max = self.extent
        if isinstance(x, float) and isinstance(y, float):  # one point: no arrays (the sims' path)
            return x_min + margin <= x <= x_max - margin and y_min + margin <= y <= y_max - margin
        x, y = np.asarray(x), np.asarray(y)
        return (
            (x >= x_min + margin)
            & (x <= x_max - margin)
            & (y >= y_min + margin)
            & (y <= y_max - margin)
        )

    # ---- lookup -------------------------------------------------------------------------------
    def height_at(self, x, y) -> np.ndarray:
        """Ground-truth height [m] at world (x, y), bilinear; NaN outside the terrain."""
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        rows, cols = self.shape
        u = (x - self.origin[0]) / self.resolution
        w = (y - self.origin[1]) / self.resolution
        inside = (u >= 0) & (u <= cols - 1) & (w >= 0) & (w <= rows - 1)
        u = np.clip(u, 0, cols - 1)
        w = np.clip(w, 0, rows - 1)
        j0 = np.minimum(np.floor(u).astype(int), cols - 2)
        i0 = np.minimum(np.floor(w).astype(int), rows - 2)
        fu, fw = u - j0, w - i0
        h = self.heights
        z = (
            h[i0, j0] * (1 - fu) * (1 - fw)
            + h[i0, j0 + 1] * fu * (1 - fw)
            + h[i0 + 1, j0] * (1 - fu) * fw
            + h[i0 + 1, j0 + 1] * fu * fw
        )
        return np.where(inside, z, np.nan)

    def sampler(self) -> core.TerrainSampler:
        """The core's sampler of these heights (`height_at` in C++, and the max-z grids of
        the ground-truth perception); built once."""
        if "sampler" not in self._derived:
            self._derived["sampler"] = core.TerrainSampler(
                self.heights, self.origin[0], self.origin[1], self.resolution
            )
        return self._derived["sampler"]

    def stances(self, poses, body: dict[str, float | bool] | None = None) -> np.ndarray:
        """How a Husky stands at each pose (x, y, yaw) [m, m, rad] of (N, 3) `poses`: the core's
        restOnGround, (N, 6) = z [m], slope ahead and to the left [m/m], roll and pitch [rad],
        protrusion of the ground under the chassis box above the wheel plane [m]; NaN where a
        wheel stands off the terrain. `body`: KinematicHusky geometry overrides (wheelbase,
        track, chassis_length, chassis_width, clearance, wheel_radius, rigid; by default the
        kinematic world's Husky: a rigid body on wheels of its radius)."""
        key = ("stances", tuple(sorted((body or {}).items())))
        if key not in self._derived:
            self._derived[key] = core.KinematicHusky(
                self.heights, self.origin[0], self.origin[1], self.resolution, dict(body or {})
            )
        return self._derived[key].stances(np.asarray(poses, dtype=np.float64).reshape(-1, 3))

    def sample_axes(self) -> tuple[np.ndarray, np.ndarray]:
        """World x [m] of every column and y [m] of every row of the samples."""
        rows, cols = self.shape
        return (
            self.origin[0] + np.arange(cols) * self.resolution,
            self.origin[1] + np.arange(rows) * self.resolution,
        )

    def _memo(self, key, compute) -> np.ndarray:
        """compute() once per key, returned read-only (the heights never change)."""
        if key not in self._derived:
            value = compute()
            value.setflags(write=False)
            self._derived[key] = value
        return self._derived[key]

    def slope_deg(self) -> np.ndarray:
        """Ground slope [deg] at every sample (central differences); read-only."""

        def compute() -> np.ndarray:
            gy, gx = np.gradient(self.heights, self.resolution)
            return np.degrees(np.arctan(np.hypot(gx, gy)))

        return self._memo("slope_deg", compute)

    def stable_mask(
        self, max_slope_deg: float = 10.0, radius: float = 0.8, margin: float = 0.0
    ) -> np.ndarray:
        """Samples where a robot of `radius` [m] stands on ground no steeper than
        `max_slope_deg` everywhere under it (a curb edge is ~45 deg), `margin` [m] inside;
        read-only."""

        def compute() -> np.ndarray:
            gentle = self.slope_deg() <= max_slope_deg
            k = math.ceil(radius / self.resolution)
            yy, xx = np.mgrid[-k : k + 1, -k : k + 1]
            disc = (xx**2 + yy**2) * self.resolution**2 <= radius**2
            mask = ndimage.binary_erosion(gentle, structure=disc, border_value=0)
            x, y = self.sample_axes()
            return mask & self.contains(x[None, :], y[:, None], margin=max(margin, radius))

        return self._memo(("stable_mask", max_slope_deg, radius, margin), compute)

    # ---- construction -------------------------------------------------------------------------
    @classmethod
    def generate(
        cls, family: str, seed: int, params: TerrainParams | None = None, variant: int = 0
    ) -> Terrain:
        """A seeded terrain of `family` (one of FAMILIES), centred on the world origin.
        `variant` > 0 draws another terrain for the same seed (the benchmark's redraw when a
        terrain has no task of the kind an episode asks for); 0 is the seed's own terrain."""
        if family not in FAMILIES:
            raise ValueError(f"unknown terrain family {family!r}; choose one of {FAMILIES}")
        if variant < 0:
            raise ValueError(f"terrain variant must be >= 0, got {variant}")
        p = params or TerrainParams()
        rng = np.random.default_rng(seed if variant == 0 else [seed, variant])
        n = round(p.size / p.resolution) + 1
        if family in _HILL_SCALE:
            gain = rng.uniform(*GAIN_RANGE[family])
            heights = gain * _unit_hills(rng, n, p.resolution, _HILL_SCALE[family])
            if family in _HAZARD_FAMILIES and p.hazards:
                heights = _add_hazards(rng, heights, p.resolution)
        elif family == "curb":
            heights = _city_curbs(rng, n, p.resolution)
        else:
            heights = _FLAT_ROUGHNESS * _unit_hills(rng, n, p.resolution, 1.0)
        half = (n - 1) * p.resolution / 2
        return cls(heights, p.resolution, (-half, -half), family, seed, variant)

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        resolution: float | None = None,
        z_scale: float = 1.0,
        key: str | None = None,
    ) -> Terrain:
        """A terrain from a height array in .npy or .npz (e.g. a digital elevation model).

        Heights are multiplied by `z_scale` (to metres) and shifted so that the lowest is 0.
        An .npz may carry ``heights`` (or exactly one array, or the one named by `key`) and a
        scalar ``resolution`` [m]; an explicit `resolution` argument wins. The terrain is
        centred on the world origin. Raises TerrainFileError with the reason on a bad file.
        """
        path = Path(path)
        if not path.is_file():
            raise TerrainFileError(f"{path}: no such terrain file")
        try:
            data = np.load(path, allow_pickle=False)
        except Exception as e:  # numpy raises several types for corrupt files
            raise TerrainFileError(f"{path}: not a readable .npy/.npz file ({e})") from e
        file_resolution = None
        if isinstance(data, np.lib.npyio.NpzFile):
            with data:
                names = list(data.files)
                if key is None:
                    arrays = [k for k in names if k != "resolution"]
                    key = (
                        "heights"
                        if "heights" in names
                        else (arrays[0] if len(arrays) == 1 else None)
                    )
                if key is None or key not in names:
                    raise TerrainFileError(
                        f"{path}: cannot tell which array holds heights (arrays: {names}); "
                        "name it 'heights' or pass key="
                    )
                try:
                    heights = data[key]
                    if "resolution" in names:
                        file_resolution = float(data["resolution"])
                except Exception as e:
                    raise TerrainFileError(f"{path}: corrupt array {key!r} ({e})") from e
        else:
            heights = data
        resolution = resolution if resolution is not None else file_resolution
        if resolution is None:
            raise TerrainFileError(f"{path}: no resolution in the file; pass resolution= [m]")
        if not np.issubdtype(np.asarray(heights).dtype, np.number) or np.ndim(heights) != 2:
            raise TerrainFileError(
                f"{path}: heights must be a 2-D numeric array, got "
                f"{np.asarray(heights).dtype} of shape {np.shape(heights)}"
            )
        heights = np.asarray(heights, dtype=np.float64) * z_scale
        if not np.all(np.isfinite(heights)):
            raise TerrainFileError(
                f"{path}: {int(np.sum(~np.isfinite(heights)))} heights are NaN or infinite"
            )
        if min(heights.shape) < 8:
            raise TerrainFileError(f"{path}: {heights.shape} is too small (at least 8 x 8)")
        if not (math.isfinite(resolution) and resolution > 0):
            raise TerrainFileError(f"{path}: resolution must be > 0 m, got {resolution}")
        rows, cols = heights.shape
        origin = (-(cols - 1) * resolution / 2, -(rows - 1) * resolution / 2)
        return cls(heights - heights.min(), float(resolution), origin, "file", None)

    def save(self, path: str | Path) -> None:
        """Writes heights and resolution to an .npz that `from_file` reads back."""
        np.savez_compressed(path, heights=self.heights, resolution=self.resolution)


def _unit_hills(rng: np.random.Generator, n: int, resolution: float, scale: float) -> np.ndarray:
    """Smooth random hills on an n x n grid, min-max scaled to [0, 1].

    White noise on a coarse grid (a quarter of `scale` per sample) is Gaussian-smoothed with a
    kernel of std `scale` [m], plus a finer layer of std 0.4 `scale`, then cubic-interpolated
    at the samples: cheap even for large terrains.
    """
    coarse_res = scale / 4
    m = math.ceil((n - 1) * resolution / coarse_res) + 1
    base = ndimage.gaussian_filter(rng.standard_normal((m, m)), 4.0, mode="reflect")
    fine = ndimage.gaussian_filter(rng.standard_normal((m, m)), 1.6, mode="reflect")
    field = base / base.std() + 0.35 * fine / fine.std()
    fine_in_coarse = np.arange(n) * (resolution / coarse_res)  # coarse index of each sample
    rows, cols = np.meshgrid(fine_in_coarse, fine_in_coarse, indexing="ij")
    field = ndimage.map_coordinates(field, [rows, cols], order=3, mode="nearest")
    return (field - field.min()) / (field.max() - field.min())


def _add_hazards(rng: np.random.Generator, heights: np.ndarray, resolution: float) -> np.ndarray:
    """`heights` with HAZARDS features placed uniformly over the inner 80 % of the terrain.

    - rock: a dome of radius 0.5-1.2 m, its flanks steeper than 45 deg near the ground;
    - wall: 2-8 m long, 0.2-0.4 m thick, vertical sides;
    - ditch: 4-12 m long, 0.8-1.6 m wide, cut below the local ground;
    - terrace: a raised plateau 3-8 m by 2-5 m whose banks rise within one sample.
    Each one's height (or depth) is uniform in HAZARD_HEIGHT_RANGE, relative to the ground
    under it (its lowest sample for raised features, its highest for ditches).
    """
    n = heights.shape[0]
    half = (n - 1) * resolution / 2
    axis = np.linspace(-half, half, n)
    gx, gy = np.meshgrid(axis, axis)
    area_scale = (2 * half / 40.0) ** 2
    low, high = HAZARD_COUNT_RANGE
    count = int(rng.integers(max(1, round(low * area_scale)), max(2, round(high * area_scale))))
    out = heights.copy()
    for _ in range(count):
        kind = HAZARDS[int(rng.integers(len(HAZARDS)))]
        cx, cy = rng.uniform(-0.8 * half, 0.8 * half, size=2)
        angle = rng.uniform(0, math.pi)
        size = rng.uniform(*HAZARD_HEIGHT_RANGE)
        c, s = math.cos(angle), math.sin(angle)
        along = (gx - cx) * c + (gy - cy) * s
        across = -(gx - cx) * s + (gy - cy) * c
        if kind == "rock":
            radius = rng.uniform(0.5, 1.2)
            r2 = (along**2 + across**2) / radius**2
            inside = r2 < 1.0
            if not inside.any():
                continue
            base = heights[inside].min()
            dome = base + size * np.sqrt(np.clip(1.0 - r2, 0.0, None))
            out = np.where(inside, np.maximum(out, dome), out)
            continue
        length, width = {
            "wall": (rng.uniform(2, 8), rng.uniform(0.2, 0.4)),
            "ditch": (rng.uniform(4, 12), rng.uniform(0.8, 1.6)),
            "terrace": (rng.uniform(3, 8), rng.uniform(2, 5)),
        }[kind]
        inside = (np.abs(along) <= length / 2) & (np.abs(across) <= width / 2)
        if not inside.any():
            continue
        if kind == "ditch":
            out = np.where(inside, np.minimum(out, heights[inside].max() - size), out)
        else:
            out = np.where(inside, np.maximum(out, heights[inside].min() + size), out)
    return out


def _city_curbs(rng: np.random.Generator, n: int, resolution: float) -> np.ndarray:
    """Flat ground with raised rectangular blocks (sidewalks) and thin kerb strips."""
    heights = _CURB_ROUGHNESS * _unit_hills(rng, n, resolution, 1.0)
    half = (n - 1) * resolution / 2
    axis = np.linspace(-half, half, n)
    gx, gy = np.meshgrid(axis, axis)
    shapes = [("block", rng.uniform(4, 12), rng.uniform(2, 6)) for _ in range(rng.integers(3, 6))]
    shapes += [
        ("kerb", rng.uniform(5, 15), rng.uniform(0.3, 0.5)) for _ in range(rng.integers(2, 5))
    ]
    for _, length, width in shapes:
        cx, cy = rng.uniform(-0.7 * half, 0.7 * half, size=2)
        angle = rng.uniform(0, math.pi)
        c, s = math.cos(angle), math.sin(angle)
        along = (gx - cx) * c + (gy - cy) * s
        across = -(gx - cx) * s + (gy - cy) * c
        inside = (np.abs(along) <= length / 2) & (np.abs(across) <= width / 2)
        height = rng.uniform(*CURB_HEIGHT_RANGE)
        heights = np.where(inside, np.maximum(heights, _CURB_ROUGHNESS + height), heights)
    return heights
