"""``standup learn``: one Q(lambda) learning run, its greedy route and its records, into --out."""

from __future__ import annotations

import sys

from standup.config import load_config
from standup.exceptions import InputError


def add_parser(sub) -> None:
    p = sub.add_parser("learn", help="learn a Crouch-to-Stand route with Q(lambda) and write it to --out")
    p.add_argument("--config", help="a TOML file overlaying the defaults")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0); one seed, one result, bit for bit")
    p.add_argument("--episodes", type=int, help="episodes (default [learning] episodes)")
    p.add_argument("--urdf", help="a sagittal URDF (default: the bundled NAO)")
    p.add_argument("--out", required=True, help="output directory (refused if it holds an earlier run)")
    p.add_argument("--force", action="store_true", help="overwrite an earlier run in --out")
    p.add_argument("--no-plot", action="store_true", help="skip reward_curve.png")
    p.set_defaults(func=run)


def run(args) -> int:
    from tqdm import tqdm

    from standup.files import prepare_out_dir
    from standup.learning import learn
    from standup.model import SagittalModel
    from standup.run_files import MARKER, write_run

    from standup.sim import check_sim_config

    config = load_config(args.config)
    check_sim_config(config, args.config or "defaults")
    if args.episodes is not None and args.episodes < 1:
        raise InputError("--episodes", f"must be at least 1, not {args.episodes}")
    if args.seed < 0:
        raise InputError("--seed", f"must not be negative, not {args.seed}")
    model = SagittalModel(args.urdf)
    prepare_out_dir(args.out, args.force, marker=MARKER)  # refuse before learning, not after
    episodes = args.episodes if args.episodes is not None else config["learning"]["episodes"]
    with tqdm(total=episodes, unit="ep", desc=f"learn seed {args.seed}", file=sys.stderr,
              disable=None, leave=False) as bar:
        def progress(done, total):
            bar.update(done - bar.n)

        result = learn(model, config, args.seed, episodes=episodes, progress=progress)
    out = write_run(args.out, result, model, force=True, plot=not args.no_plot)
    print(f"seed {args.seed}: greedy route {result.greedy_outcome}, reward {result.greedy_reward:.4f}, "
          f"{result.greedy_route.duration_s:.2f} s; {episodes} episodes, {result.steps_total} steps in "
          f"{result.wall_s:.2f} s ({result.steps_per_s / 1e6:.2f} M steps/s) -> {out}")
    return 0
