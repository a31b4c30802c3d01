"""How far an exported network's float32 output may move between two CPUs: the tolerance of
its golden pair, derived from the sums the network computes.

A float32 sum of n terms (a dot product of a Linear or Conv2d, a mean, a LayerNorm's mean and
variance) has a rounding error that depends on the order of the additions, and the order is
the kernel's: SIMD width, blocking, fused multiply-adds and the thread split all differ between
CPUs and between the kernels one CPU offers (``ATEN_CPU_CAPABILITY``, ``ONEDNN_MAX_CPU_ISA``).
Each addition rounds by at most u |partial sum| (u = 2^-24); the worst case over a sum is
n u sum|terms| (Higham, *Accuracy and Stability of Numerical Algorithms*, Thm 3.1), but the
roundings behave like independent zero-mean draws, so the error of a sum grows like sqrt(n) u
sum|terms| and stays below lambda sqrt(n) u sum|terms| with probability at least
1 - 2 exp(-lambda^2 / 2) (Higham and Mary, SIAM J. Sci. Comput. 2019). The sums of successive
layers round independently of each other too, and to first order their errors add (ReLU, tanh
and sigmoid are 1-Lipschitz, each layer's weights are well scaled), so over all N = sum_l n_l
additions one machine's output lies within

    lambda u sqrt(N) max(1, max|y|)

of the exact value, with max(1, max|y|) standing in for sum|terms| of a well-scaled network.
Two machines each sit within that of the exact value, hence the factor 2 in `golden_atol`;
lambda = 4 gives a probability of at most 7e-4 to exceed it.

The shipped networks (`sum_lengths`): the attention branch on a 40 x 40 grid sums 8, 9, 1 600,
8, 2, 8 and 18 terms (N = 1 653, atol 3.0e-5 with max|A| = 1.56); the Attn-DRL actor adds the
reduction conv (200), the LayerNorms (2 x 1 296, 4 x 128), its vector branch (25, 128) and the
merged FC layers (1 424, 256, 64) (N = 6 846, atol 3.9e-5); the DWA-RL row scorer sums 50, 64
and 64 (N = 178, atol 1.8e-5 with max|logit| = 2.87). On one machine their float32 outputs
differ from a float64 evaluation by 3e-7 to 1.5e-6. A weight nudged by 1e-3 or one input cell
moved changes an output by more than the atol (the pytest of the shipped models shows both);
a nudge of a weight whose unit is dead (ReLU) or saturated (tanh) does not, and no tolerance
above float32's noise could see it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
import torch

UNIT_ROUNDOFF = 2.0**-24  # float32, round to nearest
LAMBDA = 4.0

# Modules that compute no sum of their own (containers, element-wise maps, concatenations).
_NO_SUMS = {
    "AttnDrlActor",
    "AttnDrlFeatures",
    "CBAM",
    "DwaRlPolicyNet",
    "DwaRlRowScorer",
    "Flatten",
    "Identity",
    "MapAttentionBranch",
    "ReLU",
    "RowFeatures",
    "Sequential",
    "Sigmoid",
    "Tanh",
}


def _channels(module: torch.nn.Module) -> int:
    """C of the map branch: the output channels of the first Conv2d."""
    for _, sub in module.named_modules():
        if getattr(sub, "original_name", type(sub).__name__) == "Conv2d":
            return int(sub.weight.shape[0])
    raise ValueError("no Conv2d: the module has no map branch")


def sum_lengths(module: torch.nn.Module, grid_cells: int = 0) -> list[int]:
    """The length n of every float32 sum `module` computes once per output value, walking its
    submodules (a TorchScript file's or a Python module's). `grid_cells` is n x n of the map
    input (CBAM's channel attention averages over it). Raises on a module kind it has no rule
    for, so a new layer cannot slip past the tolerance."""
    lengths: list[int] = []
    for name, sub in module.named_modules():
        kind = getattr(sub, "original_name", type(sub).__name__)
        if kind == "Conv2d":
            lengths.append(math.prod(sub.weight.shape[1:]))  # in_channels x kh x kw
        elif kind == "Linear":
            lengths.append(int(sub.weight.shape[1]))
        elif kind == "LayerNorm":
            n = int(sub.weight.shape[0])
            lengths += [n, n]  # mean, then variance
        elif kind == "ChannelAttention":
            if grid_cells < 1:
                raise ValueError("a module with CBAM channel attention needs grid_cells")
            lengths.append(grid_cells)  # the average pool over the grid
        elif kind == "SpatialAttention":
            lengths.append(_channels(module))  # the channel mean
        elif kind == "AttentionMask":
            lengths.append(_channels(module))  # A = sum_k F_ref[k], Eq. 7
        elif kind not in _NO_SUMS:
            raise ValueError(f"no float32 sum rule for {kind} ({name or 'the module'})")
    return lengths


def golden_atol(lengths: Iterable[int], output: np.ndarray) -> float:
    """The absolute tolerance between one CPU's float32 output and another's (module
    docstring): 2 lambda u sqrt(sum_l n_l) max(1, max|output|)."""
    scale = max(1.0, float(np.max(np.abs(output))))
    return 2.0 * LAMBDA * UNIT_ROUNDOFF * math.sqrt(sum(lengths)) * scale


def module_atol(module: torch.nn.Module, output: np.ndarray, grid_cells: int = 0) -> float:
    """`golden_atol` of `module`'s own sums for its golden output."""
    return golden_atol(sum_lengths(module, grid_cells), output)


def terrain_chain_atols(
    elevation: np.ndarray,
    normalized_elevation: np.ndarray,
    gradient: np.ndarray,
    attention: np.ndarray,
    attention_atol: float,
    resolution: float,
) -> dict[str, float]:
    """Tolerances of the cost-map chain's golden grids (test/fixtures/terrain_*.txt, written
    with numpy) against the C++ core's float32 results, for the shifted cost form without a
    slope term (the fixture's). Each is twice (two implementations, each off from the exact
    value) the rounding its operations can add:

    - E_N (Eq. 3): a shift, the span and an addition, 3 roundings of values up to max|E|;
    - G = |grad E|: each central difference of two float32 heights carries their rounding,
      u max|E| / resolution per component, and the division and the root add 3 u max|G|; the
      heading vector h is a column of G;
    - C scaled (Eq. 11): A enters through raw = W A / mean|A| (W = E_N - min E_N), so
      |d raw| <= (max W + max raw) |dA| / mean|A|, and the shift by min raw and the division by
      the span together move a scaled value by at most 100 x 4 |d raw| / span; its own 4
      roundings add 4 u 100.
    """
    u = UNIT_ROUNDOFF
    e_max = float(np.max(np.abs(elevation)))
    g_max = float(np.max(np.abs(gradient)))
    weight = normalized_elevation - normalized_elevation.min()
    mean_abs = float(np.mean(np.abs(attention)))
    raw = weight * attention / mean_abs
    span = float(raw.max() - raw.min())
    d_raw = (float(weight.max()) + float(raw.max())) * attention_atol / mean_abs
    return {
        "normalized_elevation": 2.0 * 3.0 * u * e_max,
        "gradient": 2.0 * (u * e_max / resolution + 3.0 * u * g_max),
        "cost_scaled": 100.0 * 4.0 * d_raw / span + 2.0 * 4.0 * u * 100.0,
    }
