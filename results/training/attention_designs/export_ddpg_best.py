"""Exports the attention branch of runs/attn_drl_fast's best checkpoint (step 40 000, the best
held-out score of the run so far) for the closed-loop screens of this folder. The run was still
training, which terp-export refuses; this reads the best checkpoint only:

    .venv/bin/python results/training/attention_designs/export_ddpg_best.py
"""

from pathlib import Path

from terp_training.export.torchscript import export_attention_mask
from terp_training.export.trained import load_model
from terp_training.train.run import RunDir
from terp_training.train.tilt_attention import TiltAttentionParams, draw_maps

OUT = Path(__file__).resolve().parent / "ddpg_fast_40k" / "attention.pt"
run = RunDir(Path("runs/attn_drl_fast"))
mask = load_model(run, "best").actor.features_extractor.attention_mask()
golden = draw_maps(1, TiltAttentionParams(), 12345, progress=False).normalized_elevation[0]
meta = {"what": "attention branch of runs/attn_drl_fast best (step 40 000), a screen"}
export_attention_mask(mask, OUT, golden, meta)
print(OUT)
