"""Wall time of the paper's whole protocol (125 sets x 5 runs, then 50 runs of the best) on this machine.

Also: runs per second, and the speed-up from 1 to N local workers on a subset of the sweep (the same
runs each time, in a fresh folder each time, worker start-up included). Results go to stdout and to
``--json`` (default ``benchmarks/results/bench_protocol.json``); the sweep's outputs stay in ``--out``.

    python benchmarks/bench_protocol.py                       # default configuration, 2 workers
    python benchmarks/bench_protocol.py --subset 12 --skip-full   # only the speed-up
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import tempfile
import time
from pathlib import Path

from standup.config.load import load_config
from standup.learn.qlambda import warm_up
from standup.model.sagittal import SagittalModel
from standup.protocol.backends import local_cores, make_backend
from standup.protocol.calibration import (
    calibration_jobs,
    learning_task,
    make_payload,
    run_best,
    run_calibration,
    run_record,
)
from standup.protocol.grid import PARAMETERS, default_grid
from standup.protocol.sweep import RunStore, run_sweep


def time_subset(model, config, n_runs: int, workers: int, root: Path) -> float:
    """Wall time (s) of ``n_runs`` runs spread evenly over the default sweep, with ``workers`` local workers
    (worker start-up included: it is part of every sweep)."""
    jobs = calibration_jobs(default_grid(config), int(config["calibration"]["runs"]),
                            int(config["calibration"]["seed"]))
    jobs = jobs[::max(1, len(jobs) // n_runs)][:n_runs]
    store = RunStore(root / f"subset-w{workers}", {"stage": "bench-subset", "workers": workers}).open()
    start = time.perf_counter()
    engine = make_backend("local", workers)
    try:
        run_sweep(store, jobs, engine, learning_task, make_payload(model, config, with_outputs=False),
                  on_result=run_record, progress=f"subset, {workers} worker(s)")
    finally:
        engine.close()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=local_cores(), help="workers of the full protocol")
    parser.add_argument("--subset", type=int, default=24, help="runs timed with 1 and with --workers workers")
    parser.add_argument("--skip-full", action="store_true", help="only the speed-up subset")
    parser.add_argument("--out", help="folder for the protocol's outputs (default: a temporary one, removed)")
    parser.add_argument("--json", default=str(Path(__file__).parent / "results" / "bench_protocol.json"))
    args = parser.parse_args()

    model, config = SagittalModel(), load_config()
    warm_up(model, config)  # numba cache loaded/compiled once, outside every timing
    tmp = Path(tempfile.mkdtemp(prefix="bench-protocol-"))
    report = {"machine": {"cores": local_cores(), "python": platform.python_version(),
                          "load_average_start": os.getloadavg()},
              "episodes_per_run": config["learning"]["episodes"]}
    try:
        t1 = time_subset(model, config, args.subset, 1, tmp)
        tn = time_subset(model, config, args.subset, args.workers, tmp)
        report["subset"] = {"runs": args.subset, "wall_s_1_worker": t1, f"wall_s_{args.workers}_workers": tn,
                            "speedup": t1 / tn, "runs_per_s_1_worker": args.subset / t1,
                            f"runs_per_s_{args.workers}_workers": args.subset / tn}
        print(f"subset of {args.subset} runs: 1 worker {t1:.1f} s, {args.workers} workers {tn:.1f} s, "
              f"speed-up {t1 / tn:.2f}")
        if not args.skip_full:
            out = Path(args.out) if args.out else tmp / "protocol"
            grid = default_grid(config)
            start = time.perf_counter()
            cal = run_calibration(model, config, grid, out_dir=out / "calibration", workers=args.workers)
            t_cal = time.perf_counter() - start
            best = run_best(model, config, cal.best_params, out_dir=out / "best", workers=args.workers)
            t_total = time.perf_counter() - start
            n = len(cal.records) + len(best.records)
            cpu_s = sum(r.get("cpu_s", 0.0) for r in cal.records + best.records)
            report["protocol"] = {
                "runs": n, "sets": len(grid), "runs_per_set": cal.runs_per_set, "best_runs": len(best.records),
                "workers": args.workers, "calibration_wall_s": t_cal, "best_wall_s": t_total - t_cal,
                "wall_s": t_total, "runs_per_s": n / t_total, "ran_now": cal.ran + best.ran,
                "worker_cpu_s": cpu_s, "cpu_s_per_run": cpu_s / n,
                "unloaded_estimate_wall_s": cpu_s / args.workers,
                "calibrated_params": cal.best_params, "calibration_score": cal.best_score,
                "ranking_top5": [{"params": r["params"], "score": r["score"]} for r in cal.ranking[:5]],
                "best_reward": best.winner_reward, "best_run": best.winner_run,
                "best_mean_reward": sum(best.rewards) / len(best.rewards), "outputs": str(out)}
            print(f"protocol: {n} runs in {t_total:.1f} s ({t_total / 60:.2f} min; calibration {t_cal:.1f} s, "
                  f"best {t_total - t_cal:.1f} s) = {n / t_total:.2f} runs/s with {args.workers} workers")
            print(f"worker CPU time {cpu_s:.0f} s ({cpu_s / n:.2f} s per run): on {args.workers} otherwise idle "
                  f"cores the protocol would take about {cpu_s / args.workers / 60:.1f} min")
            print("calibrated: " + ", ".join(f"{p} = {cal.best_params[p]:g}" for p in PARAMETERS)
                  + f" (score {cal.best_score:.4f}); best of {len(best.records)}: reward {best.winner_reward:.4f}")
        report["machine"]["load_average_end"] = os.getloadavg()
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(report, indent=2) + "\n")
        print(f"wrote {args.json}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
