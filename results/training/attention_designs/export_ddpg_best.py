"""Exports the attention branch of runs/attn_drl_fast's best held-out checkpoint, whatever step
it is at, into ddpg_fast_<step/1000>k/ here, for the closed-loop screens of this folder. The run
may still be training, which terp-export refuses; this reads the best checkpoint only.
ddpg_fast_40k/ was exported so while the run was at ~230 000 steps and its best was step 40 000:

    .venv/bin/python results/training/attention_designs/export_ddpg_best.py
"""

import json
from pathlib import Path

from terp_training.export.torchscript import export_attention_mask
from terp_training.export.trained import load_model
from terp_training.train.run import RunDir
from terp_training.train.tilt_attention import TiltAttentionParams, draw_maps

run = RunDir(Path("runs/attn_drl_fast"))
step = json.loads((run.best / "best.json").read_text())["step"]
out = Path(__file__).resolve().parent / f"ddpg_fast_{step // 1000}k" / "attention.pt"
out.parent.mkdir(exist_ok=True)
mask = load_model(run, "best").actor.features_extractor.attention_mask()
golden = draw_maps(1, TiltAttentionParams(), 12345, progress=False).normalized_elevation[0]
meta = {"what": f"attention branch of runs/attn_drl_fast best (step {step}), a screen"}
export_attention_mask(mask, out, golden, meta)
print(out)
