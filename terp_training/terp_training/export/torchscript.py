"""TorchScript export as a tested contract (STYLE rule 8).

``export_attention_mask`` writes three files next to each other:

- ``NAME.pt``: the scripted E_N (1 x 1 x n x n) -> A (1 x n x n) module;
- ``NAME.golden_input.txt`` / ``NAME.golden_output.txt``: one input and the output the exported
  file gives for it, which pytest and the C++ gtest both reproduce after loading the file;
- ``NAME.json``: metadata (grid size, resolution, what the network is, where it came from).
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
    module = module.eval()
    with torchscript_quietly():
        scripted = torch.jit.script(module)
        scripted.save(str(path))
    reloaded = load_torchscript(path)
    with torch.inference_mode():
        attention = reloaded(torch.from_numpy(e_n)[None, None]).numpy()
    if attention.shape != (1, n, n):
        raise ValueError(
            f"the module maps (1, 1, {n}, {n}) to {attention.shape}, not (1, {n}, {n})"
        )
    stem = path.with_suffix("")
    save_grid(f"{stem}.golden_input.txt", e_n, f"E_N input of {path.name} (1 x 1 x {n} x {n})")
    save_grid(f"{stem}.golden_output.txt", attention[0], f"A output of {path.name} (1 x {n} x {n})")
    meta = {"file": path.name, "input_shape": [1, 1, n, n], "output_shape": [1, n, n], **metadata}
    Path(f"{stem}.json").write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
    return path
