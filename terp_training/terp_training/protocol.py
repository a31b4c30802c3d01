"""The benchmark protocol: three disjoint blocks of terrain seeds, and the fingerprint of the code
behind a result.

- training: seeds [0, 2**31), what training episodes draw (``NavigationSim.reset``);
- validation: [2**31, 2**31 + 40 000), every sweep, ablation, model selection and probe: the
  held-out evaluations during training (offset 0), the model cards (500, 600), terp-eval's
  validation episodes (20 000, the seeds every benchmark before this protocol used) and the
  crossing-obstacle episodes through ROS (30 000: eval.crossing --held-out, sim.launch held_out)
  and the fast world's agreement with pybullet (35 000: bench.fast_world);
- test: [2**31 + 40 000, 2**31 + 60 000), terp-eval's test episodes (40 000): Table I only, run
  once after the last change to what it measures.

Within a block, family k's i-th episode is seed base + offset + 1000 k + i (``held_out_episodes``).
"""

from __future__ import annotations

import hashlib
import subprocess
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from terp_training.paths import SOURCE_ROOT
from terp_training.train.heldout import HELD_OUT_BASE, HeldOutEpisode, held_out_episodes

BLOCKS: dict[str, range] = {
    "training": range(0, HELD_OUT_BASE),
    "validation": range(HELD_OUT_BASE, HELD_OUT_BASE + 40_000),
    "test": range(HELD_OUT_BASE + 40_000, HELD_OUT_BASE + 60_000),
}
# terp-eval's episodes within the held-out seeds, per split.
EVAL_OFFSETS = {"validation": 20_000, "test": 40_000}
SPLITS = tuple(EVAL_OFFSETS)


def block_of(seed: int) -> str:
    """The block a terrain seed belongs to; ValueError for a seed in none."""
    for name, block in BLOCKS.items():
        if seed in block:
            return name
    raise ValueError(f"seed {seed} lies in no seed block")


def eval_episodes(split: str, families: Iterable[str], per_family: int) -> list[HeldOutEpisode]:
    """terp-eval's episodes of `split` ("validation" or "test"), family by family."""
    if split not in EVAL_OFFSETS:
        raise ValueError(f"split must be one of {', '.join(SPLITS)}, not {split!r}")
    episodes = held_out_episodes(families, per_family, EVAL_OFFSETS[split])
    for e in episodes:
        if block_of(e.seed) != split:
            raise ValueError(f"episode seed {e.seed} of {e.family} leaves the {split} block")
    return episodes


# What a result depends on: the cores, their bindings, the Python package, the build and the
# shipped models. Documentation, results and tests are not part of it.
CODE_PATHS = (
    "CMakeLists.txt",
    "cmake",
    "terp_common",
    "terp_costmap_layer",
    "terp_local_planner",
    "terp_training/bindings",
    "terp_training/terp_training",
    "terp_training/configs",
    "models",
)
CODE_SUFFIXES = {".cpp", ".h", ".py", ".txt", ".cmake", ".toml", ".pt", ".json"}


def _git(root: Path, *args: str) -> str | None:
    try:
        run = subprocess.run(
            ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=30
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return run.stdout if run.returncode == 0 else None


def code_files(root: Path = SOURCE_ROOT) -> list[Path]:
    """The files of CODE_PATHS (git's tracked ones in a checkout), sorted."""
    listed = _git(root, "ls-files", "--", *CODE_PATHS)
    if listed is not None:
        paths = [root / p for p in listed.split()]
    else:  # not a git checkout: walk the folders
        paths = []
        for name in CODE_PATHS:
            path = root / name
            paths.extend([path] if path.is_file() else path.rglob("*"))
    return sorted(p for p in paths if p.is_file() and p.suffix in CODE_SUFFIXES)


def code_fingerprint(root: Path = SOURCE_ROOT) -> dict[str, Any]:
    """{"sha256": of the code files' paths and contents, "commit": HEAD or None, "dirty": whether
    they differ from HEAD}. Equal sha256, equal code, whatever the commit says."""
    h = hashlib.sha256()
    for path in code_files(root):
        h.update(str(path.relative_to(root)).encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    commit = _git(root, "rev-parse", "HEAD")
    status = _git(root, "status", "--porcelain", "--", *CODE_PATHS)
    return {
        "sha256": h.hexdigest(),
        "commit": commit.strip() if commit else None,
        "dirty": bool(status.strip()) if status is not None else None,
    }
