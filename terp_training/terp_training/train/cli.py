"""``terp-train``: start or resume a training run.

    terp-train attn-drl --config configs/attn_drl.toml [--run runs/attn_drl]
    terp-train dwa-rl   --config configs/dwa_rl.toml   [--run runs/dwa_rl]
    terp-train attn-drl --run runs/attn_drl --resume [--total-steps N]
    terp-train tilt-attention [--config tilt_attention] [--run runs/tilt_attention]

A run folder holds one run; starting into a folder that has one is refused. Ctrl-C saves a
checkpoint and exits; ``--resume`` continues from the last checkpoint (see train.run).
``tilt-attention`` trains the attention branch alone on the tilt model's labels
(train.tilt_attention; minutes, rerun rather than resumed).
Exit status: 0 finished, 3 stopped before total_steps (resume to continue), 2 bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from terp_training.paths import resolve_config
from terp_training.train import tilt_attention
from terp_training.train.config import ALGORITHMS, ConfigError, TrainConfig
from terp_training.train.run import RunDir, RunError, train


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["tilt-attention"]:
        return tilt_attention.main(argv[1:])
    parser = argparse.ArgumentParser(prog="terp-train", description=__doc__.split("\n\n")[0])
    parser.add_argument("algo", choices=(*ALGORITHMS, "tilt-attention"))
    parser.add_argument(
        "--config",
        type=resolve_config,
        help="TOML config, or a shipped one by name (attn_drl, dwa_rl); needed for a new run",
    )
    parser.add_argument("--run", type=Path, help="run folder (default: runs/<config name>)")
    parser.add_argument("--resume", action="store_true", help="continue the run in --run")
    parser.add_argument("--total-steps", type=int, help="override run.total_steps")
    parser.add_argument("--stop-after", type=int, help="end this session after N more steps")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    if args.run is None:
        if args.config is None:
            parser.error("give --config (new run) or --run (resume)")
        args.run = Path("runs") / args.config.stem
    try:
        config = TrainConfig.load(args.config, args.algo) if args.config else None
        if config is None and args.resume:
            run = RunDir(args.run)
            if not run.exists():
                raise RunError(f"{args.run} holds no run to resume (no config.json)")
            config = run.load_config()
            if config.run.algo != args.algo:
                raise ConfigError(f"{args.run} is a {config.run.algo} run, not {args.algo}")
        if config is not None and args.total_steps is not None:
            config = config.replace_run(total_steps=args.total_steps)
        session = train(
            config,
            args.run,
            resume=args.resume,
            progress=not args.no_progress,
            stop_after=args.stop_after,
        )
    except (ConfigError, RunError, ValueError) as error:
        print(f"terp-train: {error}", file=sys.stderr)
        return 2
    steps = session["last_step"]
    print(
        f"terp-train: {args.run}: session {session['session']} {session['ended']} at step "
        f"{steps} ({session['wall_s']:.0f} s)"
    )
    return 0 if session["ended"] == "finished" else 3


if __name__ == "__main__":
    sys.exit(main())
