"""The spread of a best-of-N: every run's 4 s routine checked and evaluated against the stock routine."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from standup.config.sections import Config
from standup.evaluate.checks import check_route
from standup.evaluate.energy import compare_metrics, evaluate_motion, motion_from_route
from standup.learn.resample import route_4s
from standup.model.route import read_route_csv

#: The savings whose spread is reported (keys of an evaluation's "total" block).
SPREAD_QUANTITIES = ("electrical_power_w", "lost_energy")


def run_route(best_dir: Path, record: dict, model, params_cfg: Config):
    """The greedy route of one best-of-N run: its ``route.csv`` in ``best/runs/<key>/`` when the run's
    outputs are there, else learned again from its seed (bit-for-bit the same run)."""
    path = Path(best_dir) / "runs" / str(record.get("key", "")) / "route.csv"
    if record.get("key") and path.is_file():
        return read_route_csv(path)
    from standup.learn.qlambda import learn

    return learn(model, params_cfg, record["seed"]).greedy_route


def evaluate_run(route, record: dict, model, cfg: Config, stock_metrics: dict) -> dict:
    """One run's row: outcome, whether its 4 s routine passes ``standup check`` (which includes the
    torque-speed envelope), and (when it stood) its savings against the stock routine (%)."""
    row = {"run": record["run"], "seed": record["seed"], "reward": record["reward"], "outcome": record["outcome"],
           "stood": record["outcome"] == "stood", "passed": False, "failed": [], "saving_pct": None,
           "com_x_mean_m": None}
    if not row["stood"]:
        return row
    routine = route_4s(route, model, cfg)
    report = check_route(routine, model, cfg)
    row["failed"] = [r.name for r in report.failed]
    row["passed"] = report.passed
    metrics = evaluate_motion(model, motion_from_route(routine, cfg, f"run {record['run']}"), cfg).metrics
    saving = compare_metrics(metrics, stock_metrics)["total"]
    row["saving_pct"] = {k: saving[k] for k in SPREAD_QUANTITIES}
    row["com_x_mean_m"] = metrics["com"]["x_mean_m"]
    return row


def quartiles(values: list[float]) -> dict | None:
    """Median, first and third quartile and interquartile range (numpy's linear percentiles), or None."""
    if not values:
        return None
    q1, median, q3 = (float(x) for x in np.percentile(values, [25, 50, 75]))
    return {"median": median, "q1": q1, "q3": q3, "iqr": q3 - q1, "n": len(values)}


def spread_summary(rows: list[dict]) -> dict:
    """Fractions that stood and passed, and the quartiles of the savings over the stood runs and over
    the passing runs."""
    n = len(rows)
    stood = [r for r in rows if r["stood"]]
    passed = [r for r in stood if r["passed"]]

    def savings(group):
        return {k: quartiles([r["saving_pct"][k] for r in group if r["saving_pct"][k] is not None])
                for k in SPREAD_QUANTITIES}

    def com_mm(group):
        return quartiles([1000.0 * r["com_x_mean_m"] for r in group if r.get("com_x_mean_m") is not None])

    return {"runs": n, "stood": len(stood), "passed": len(passed),
            "stood_fraction": len(stood) / n if n else None,
            "passed_fraction": len(passed) / n if n else None,
            "passed_fraction_of_stood": len(passed) / len(stood) if stood else None,
            "saving_pct_stood": savings(stood), "saving_pct_passed": savings(passed),
            "com_x_mean_mm_stood": com_mm(stood), "com_x_mean_mm_passed": com_mm(passed),
            "definition": "every best-of-N run's greedy route retimed to the 4 s routine; passed = standup check "
                          "passes (torque-speed envelope included); savings against the stock routine "
                          "(100 (stock - run) / stock), and the 4 s routine's CoM x mean (mm, Fig. 9's); quartiles by "
                          "linear interpolation"}
