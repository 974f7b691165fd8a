"""Success rate of the default learner over many seeds, and its learning time (wall and CPU).

A seed "stands up" when its greedy route after learning ends in "stood" (positive Eq. 5 reward).

    .venv/bin/python benchmarks/bench_learning_seeds.py [--seeds 20] [--first-seed 0] [--config F] [--episodes N]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from standup.config.load import load_config
from standup.learn.qlambda import learn
from standup.model.sagittal import SagittalModel


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20, help="how many seeds")
    parser.add_argument("--first-seed", type=int, default=0, help="seeds first..first+seeds-1")
    parser.add_argument("--config")
    parser.add_argument("--episodes", type=int)
    parser.add_argument("--urdf")
    args = parser.parse_args()
    model, config = SagittalModel(args.urdf), load_config(args.config)
    learn(model, config, seed=0, episodes=2)  # compile / load the numba cache
    rows = []
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        cpu = time.process_time()
        r = learn(model, config, seed=seed, episodes=args.episodes)
        cpu = time.process_time() - cpu
        rows.append((seed, r.greedy_outcome, r.greedy_reward, r.steps_total, r.wall_s, cpu))
        print(f"seed {seed:3d}: {r.greedy_outcome:8s} reward {r.greedy_reward:7.3f}  route {r.greedy_route.duration_s:4.2f} s  "
              f"{r.steps_total:9,d} steps  wall {r.wall_s:5.2f} s  cpu {cpu:5.2f} s", flush=True)
    rewards = np.array([row[2] for row in rows])
    stood = int(np.sum(rewards > 0))
    print(f"stood up: {stood}/{len(rows)} seeds ({100 * stood / len(rows):.0f} %); "
          f"reward of those: median {np.median(rewards[rewards > 0]) if stood else float('nan'):.3f}")
    print(f"learning time per run: median wall {np.median([r[4] for r in rows]):.2f} s, "
          f"median CPU {np.median([r[5] for r in rows]):.2f} s, median steps {np.median([r[3] for r in rows]):,.0f}")


if __name__ == "__main__":
    main()
