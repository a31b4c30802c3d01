"""TorchScript export as a tested contract: every exported file comes with a golden pair.

``export_attention_mask`` writes three files next to each other:

- ``NAME.pt``: the scripted E_N (1 x 1 x n x n) -> A (1 x n x n) module;
- ``NAME.golden_input.txt`` / ``NAME.golden_output.txt``: one input and the output the exported
  file gives for it, which pytest and the C++ gtest both reproduce after loading the file;
- ``NAME.json``: metadata (grid size, resolution, what the network is, where it came from) and
  ``golden_atol``, how far another CPU's output may lie from the golden output
  (`terp_training.export.tolerance`), which both tests compare with.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import torch

from terp_training.core import OBSERVATION_FEATURES
from terp_training.export.tolerance import module_atol
from terp_training.gridio import save_grid


@contextmanager
def torchscript_quietly() -> Iterator[None]:
    """torch 2.13 marks torch.jit.script/save/load as deprecated in favour of torch.export.

    TorchScript is still what libtorch loads from C++ (torch.export artefacts need AOTInductor
    or the full Python runtime), so the deprecation does not apply to our use. Only that
    warning category, and only from torch.jit, is silenced, and only inside this block.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=DeprecationWarning, module=r"torch\.jit")
        yield


def load_torchscript(path: str | Path) -> torch.jit.ScriptModule:
    """Loads a TorchScript file on the CPU, in eval mode."""
    with torchscript_quietly():
        module = torch.jit.load(str(path), map_location="cpu")
    module.eval()
    return module


def _export(
    module: torch.nn.Module,
    path: Path,
    example: np.ndarray,
    expected_output_shape: tuple[int, ...],
    describe: tuple[str, str],
    metadata: dict[str, Any],
    grid_cells: int = 0,
) -> np.ndarray:
    """Scripts and saves `module`, runs the *reloaded* file on `example` (batch of one) and
    writes the golden pair plus the metadata JSON with the pair's tolerance (`grid_cells`: n x n
    of a map input, 0 for none); returns the output. The golden files are 2-D
    text grids of the arrays' last axis (row-major, so the C++ side reads the same memory)."""
    module = module.eval()
    with torchscript_quietly():
        torch.jit.script(module).save(str(path))
    reloaded = load_torchscript(path)
    with torch.inference_mode():
        output = reloaded(torch.from_numpy(example)).numpy()
    if output.shape != expected_output_shape:
        raise ValueError(
            f"the module maps {example.shape} to {output.shape}, not {expected_output_shape}"
        )
    stem = path.with_suffix("")
    what_in, what_out = describe
    save_grid(f"{stem}.golden_input.txt", example.reshape(-1, example.shape[-1]), what_in)
    save_grid(f"{stem}.golden_output.txt", output.reshape(-1, output.shape[-1]), what_out)
    meta = {
        "file": path.name,
        "input_shape": list(example.shape),
        "output_shape": list(output.shape),
        "golden_atol": module_atol(reloaded, output, grid_cells),
        **metadata,
    }
    Path(f"{stem}.json").write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
    return output


def export_attention_mask(
    module: torch.nn.Module,
    path: str | Path,
    golden_input: np.ndarray,
    metadata: dict[str, Any],
) -> Path:
    """Scripts ``module`` (E_N -> A), saves it and its golden pair; returns the .pt path.

    ``golden_input`` is one E_N grid (n x n, metres). The golden output is computed by the
    *reloaded* file, so the pair states what the artefact does, not what the Python object did.
    """
    path = Path(path)
    e_n = np.asarray(golden_input, dtype=np.float32)
    if e_n.ndim != 2 or e_n.shape[0] != e_n.shape[1]:
        raise ValueError(f"golden_input must be an n x n grid, got shape {e_n.shape}")
    n = e_n.shape[0]
    describe = (f"E_N input of {path.name} (1 x 1 x {n} x {n})", f"A output of {path.name}")
    _export(module, path, e_n[None, None], (1, n, n), describe, metadata, grid_cells=n * n)
    return path


def export_policy(
    module: torch.nn.Module,
    path: str | Path,
    golden_observation: np.ndarray,
    metadata: dict[str, Any],
) -> Path:
    """Scripts a DWA-RL policy, observation (1, S, K, F) -> logits (1, S), with its golden pair
    (F = core.OBSERVATION_FEATURES).

    The golden input is written as an (S K) x F grid (row-major: the memory of S x K x F)."""
    path = Path(path)
    obs = np.asarray(golden_observation, dtype=np.float32)
    f = OBSERVATION_FEATURES
    if obs.ndim != 3 or obs.shape[2] != f:
        raise ValueError(f"golden_observation must be (samples, frames, {f}), got {obs.shape}")
    samples, frames, _ = obs.shape
    describe = (
        f"observation input of {path.name} ({samples} x {frames} x {f}, as {samples * frames}"
        f" x {f})",
        f"logits output of {path.name} (1 x {samples})",
    )
    _export(module, path, obs[None], (1, samples), describe, metadata)
    return path
