"""Cost of a learning step (compiled simulator + Q(lambda) update) against plain Python + pin.rnea.

Prints, from one run: microseconds per learning step and steps per second for the compiled learner,
for a plain Python learning loop (motor update, ``pin.rnea``, Q update each step), and for one bare
``pin.rnea`` call; the ratios; and the learner's peak memory. Targets: a learning step costs at most
0.4 bare ``pin.rnea`` calls (issue 17) and at least 30x less than the plain loop; memory under 100 MB.

    .venv/bin/python benchmarks/bench_learning.py [--episodes N]
"""

from __future__ import annotations

import argparse
import time
import timeit
import tracemalloc

import numpy as np
import pinocchio as pin

from standup.config.load import load_config
from standup.learn import qlambda as ql
from standup.learn.qlambda import learn, learning_params, n_states
from standup.model.motor import MotorModel
from standup.model.sagittal import SagittalModel


def rss_mb() -> float:
    """Resident set size of this process now (MB), from /proc."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def bare_rnea_us(model, repeats=200_000) -> float:
    q, v, a = model.posture("crouch"), np.full(3, 0.3), np.full(3, 1.0)
    m, d = model.model, model.data
    return min(timeit.repeat(lambda: pin.rnea(m, d, q, v, a), number=repeats, repeat=3)) / repeats * 1e6


def plain_python_us(model, config, steps=20_000, seed=0) -> float:
    """A simple but real learning step in plain Python: epsilon-greedy action, motor update (the
    exact ZOH matrices, as vector arithmetic), pin.rnea torques, a reward from them, state binning,
    one-step Q update on a numpy table."""
    dt = config.sim.control_dt_s
    d = config.sim.velocity_increment_rad_s
    motor = MotorModel.from_config(config, dt)
    lp = learning_params(model, config)
    q_table = np.zeros((n_states(lp), 9))
    rng = np.random.default_rng(seed)
    alpha, eps = config.learning.learning_rate, 0.1
    crouch = model.posture("crouch")
    m, data = model.model, model.data
    na, nk, nv, half = (int(lp[k]) for k in (ql.L_NA, ql.L_NK, ql.L_NV, ql.L_VHALF))
    lo_a, lo_k, abin, vbin = lp[ql.L_ANKLE_LO], lp[ql.L_KNEE_LO], lp[ql.L_ANGLE_BIN], lp[ql.L_VEL_BIN]

    def state(q, v):
        ia = min(na - 1, max(0, int((q[0] - lo_a) / abin)))
        ik = min(nk - 1, max(0, int((q[1] - lo_k) / abin)))
        va = min(nv - 1, max(0, int(np.floor(v[0] / vbin + 0.5)) + half))
        vk = min(nv - 1, max(0, int(np.floor(v[1] / vbin + 0.5)) + half))
        return ((ia * nk + ik) * nv + va) * nv + vk

    ad00, ad01, ad10, ad11 = motor.ad[:, 0, 0], motor.ad[:, 0, 1], motor.ad[:, 1, 0], motor.ad[:, 1, 1]
    bd0, bd1 = motor.bd[:, 0], motor.bd[:, 1]
    ac0, ac1, bc = motor.a_cont[:, 1, 0], motor.a_cont[:, 1, 1], motor.b_cont[:, 1]
    q, v, cmd, cmd_v = crouch.copy(), np.zeros(3), crouch.copy(), np.zeros(2)
    s = state(q, v)
    start = time.perf_counter()
    for _ in range(steps):
        a = int(rng.integers(9)) if rng.random() < eps else int(np.argmax(q_table[s]))
        cmd_v += (np.array([a // 3, a % 3]) - 1) * d
        cmd[:2] += cmd_v * dt
        cmd[2] = -(cmd[0] + cmd[1])
        q, v = ad00 * q + ad01 * v + bd0 * cmd, ad10 * q + ad11 * v + bd1 * cmd  # exact ZOH motor update
        acc = ac0 * q + ac1 * v + bc * cmd
        tau = pin.rnea(m, data, q, v, acc)
        s2 = state(q, v)
        r = 0.0 if np.all(np.abs(tau) < 100.0) else -10.0  # a reward from the torques, as Eq. 5 needs
        q_table[s, a] += alpha * (r + q_table[s2].max() - q_table[s, a])
        s = s2
        if not np.all(np.isfinite(q)) or abs(q[1]) > 3:
            q, v, cmd, cmd_v = crouch.copy(), np.zeros(3), crouch.copy(), np.zeros(2)
    return (time.perf_counter() - start) / steps * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=None, help="episodes of the compiled run (default: config)")
    args = parser.parse_args()
    model, config = SagittalModel(), load_config()
    learn(model, config, seed=0, episodes=2)  # compile / load the numba cache

    rss_before = rss_mb()
    tracemalloc.start()
    result = learn(model, config, seed=0, episodes=args.episodes)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss_after = rss_mb()
    step_us = result.wall_s / result.steps_total * 1e6

    rnea_us = bare_rnea_us(model)
    plain_us = plain_python_us(model, config)

    print(f"compiled learner : {step_us:8.3f} us/step  {1e6 / step_us:12,.0f} steps/s  "
          f"({result.steps_total:,} steps, {len(result.episode_rewards):,} episodes, {result.wall_s:.2f} s, "
          f"greedy {result.greedy_outcome} {result.greedy_reward:.3f})")
    print(f"plain Python loop: {plain_us:8.3f} us/step  {1e6 / plain_us:12,.0f} steps/s  (motor + pin.rnea + Q update)")
    print(f"bare pin.rnea    : {rnea_us:8.3f} us/call  {1e6 / rnea_us:12,.0f} calls/s")
    print(f"learning step / bare pin.rnea  = {step_us / rnea_us:6.2f}   (target <= 0.4)")
    print(f"plain loop / learning step     = {plain_us / step_us:6.1f}   (target >= 30)")
    print(f"learner memory: peak traced allocations {peak / 1e6:.1f} MB (Q table, traces, records), "
          f"RSS growth {rss_after - rss_before:.1f} MB   (target < 100 MB); whole process RSS {rss_after:.0f} MB "
          f"(Python, numpy, Pinocchio, numba/LLVM included)")


if __name__ == "__main__":
    main()
