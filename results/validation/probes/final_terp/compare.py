"""The two TERPs of this folder against their rows in results/validation (the same 120 tasks):
arrivals per scenario on hazard (H) and clear (C) lines, the median normalised length of the
clear-line arrivals, the failures, and the paired counts with the exact McNemar p.

Run from the repository root: ``python3 results/validation/probes/final_terp/compare.py``.
"""

import collections
import json
import sys
from math import comb


def load(p):
    return {r["key"]: r for r in map(json.loads, open(p))}


new = load(
    sys.argv[1] if len(sys.argv) > 1 else "results/validation/probes/final_terp/episodes.jsonl"
)
old = load("results/validation/episodes.jsonl")
S = ("low", "medium", "high", "curb")
for m in ("terp", "terp_no_attention"):
    keys = sorted(k for k in new if new[k]["method"] == m)
    for lab, src in (("old (cb15e2e)", old), ("new", new)):
        rs = [src[k] for k in keys]
        cells = []
        for kind in ("hazard", "clear"):
            for s in S:
                sub = [r for r in rs if r["scenario"] == s and r["line"]["kind"] == kind]
                cells.append(f"{sum(r['success'] for r in sub)}/{len(sub)}")
        tot = [sum(r["success"] for r in rs if r["line"]["kind"] == k) for k in ("hazard", "clear")]
        causes = collections.Counter(r["outcome"] for r in rs if not r["success"])
        nl = [r["normalized_length"] for r in rs if r["success"] and r["line"]["kind"] == "clear"]
        import statistics

        print(
            f"| {m}, {lab} | "
            + " | ".join(cells)
            + f" | {tot[0]}/60 | {tot[1]}/60 | {statistics.median(nl):.2f} | "
            + ", ".join(f"{c} {n}" for c, n in causes.most_common())
            + " |"
        )
    a = sum(new[k]["success"] and not old[k]["success"] for k in keys)
    b = sum(old[k]["success"] and not new[k]["success"] for k in keys)
    n = a + b
    k = min(a, b)
    p = min(1, 2 * sum(comb(n, i) for i in range(k + 1)) / 2**n) if n else 1
    print(f"- {m}: only new {a}, only old {b}, p={p:.3g}")
