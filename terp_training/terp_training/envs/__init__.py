"""Gymnasium environments of TERP, registered on import:

- ``TerpAttnDRL-v0`` (`TerpAttnDrlEnv`): the Attn-DRL training env of paper Sec. IV-B.
- ``TerpDwaRL-v0`` (`TerpDwaRlEnv`): the DWA-RL velocity-stage env (Patel et al. 2021).

    import gymnasium as gym
    import terp_training.envs  # registers both
    env = gym.make("TerpAttnDRL-v0", families=("low", "medium"))
"""

from gymnasium.envs.registration import register, registry

from terp_training.envs.attn_drl import AttnDrlRewardParams, TerpAttnDrlEnv
from terp_training.envs.dwa_rl import DwaRlRewardParams, TerpDwaRlEnv

__all__ = ["AttnDrlRewardParams", "DwaRlRewardParams", "TerpAttnDrlEnv", "TerpDwaRlEnv"]

for _id, _entry in (
    ("TerpAttnDRL-v0", "terp_training.envs.attn_drl:TerpAttnDrlEnv"),
    ("TerpDwaRL-v0", "terp_training.envs.dwa_rl:TerpDwaRlEnv"),
):
    if _id not in registry:
        register(id=_id, entry_point=_entry)
