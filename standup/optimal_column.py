"""The optimum as a third column of an evaluation: baseline / routine / optimal, and the fraction of the
possible saving that the routine achieves, (baseline - routine) / (baseline - optimal)."""

from __future__ import annotations

import json
import math
from pathlib import Path

from standup.energy import JOINTS, evaluate_motion, motion_from_route
from standup.optimal import optimal_route, saving_fraction
from standup.route import Route, read_route_csv

#: Metrics that get a saving fraction (every one where less is better).
FRACTION_KEYS = ("lost_energy", "electrical_power_w", "mean_abs_power_w", "mean_abs_torque_nm")

_SOLVED: dict[str, Route] = {}


def _cache_key(model, config: dict, duration_s: float) -> str:
    parts = {"urdf": str(model.urdf_path), "duration_s": duration_s, "optimal": config["optimal"],
             "checks": config["checks"], "electrical": config["electrical"],  # the motors' torque-speed line
             "torso": config.get("sim", {}).get("torso_pitch")}
    return json.dumps(parts, sort_keys=True, default=str)


def solve_optimal_route(model, config: dict, duration_s: float, progress: bool = False) -> Route:
    """The optimal route of ``duration_s`` (solved once per model and configuration in this process)."""
    key = _cache_key(model, config, duration_s)
    if key not in _SOLVED:
        result = optimal_route(model, config, duration_s=duration_s, progress=progress)
        if not result.success:
            from standup.exceptions import CheckFailed

            raise CheckFailed(f"the optimal route did not converge ({result.status})")
        _SOLVED[key] = result.route
    return _SOLVED[key]


def remember_optimal_route(model, config: dict, duration_s: float, route: Route) -> None:
    """Record a route solved elsewhere (a worker) as this process's solution for ``model``, ``config``
    and ``duration_s``, so ``solve_optimal_route`` does not solve it again."""
    _SOLVED[_cache_key(model, config, duration_s)] = route


def optimal_motion(spec: str | Path, model, config: dict, progress: bool = False, notes: list | None = None):
    """The optimum as a Motion for ``write_comparison``: ``spec`` "auto" solves it for the compared
    routines' duration (``[evaluation] routine_duration_s``), a path reads a route CSV written by
    ``standup optimal``; "none" gives None. With "auto", a solver that does not converge gives None
    and a line in ``notes`` (the comparison then has two columns), and so does a configuration the
    optimum cannot take (e.g. ``[sim] torso_pitch = "upright"``): a long reproduce run is not lost to it."""
    from standup.exceptions import CheckFailed, InputError

    if str(spec) == "none":
        return None
    if str(spec) == "auto":
        try:
            route = solve_optimal_route(model, config, config["evaluation"]["routine_duration_s"], progress)
        except (CheckFailed, InputError) as exc:
            if notes is not None:
                notes.append(f"no optimal column: {exc}")
            return None
    else:
        route = read_route_csv(spec)
    return motion_from_route(route, config, "optimal")


def _clean(x: float) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def fractions(routine: dict, baseline: dict, optimal: dict) -> dict:
    """Per joint and total, for each of FRACTION_KEYS: (baseline - routine) / (baseline - optimal);
    None where the optimum saves nothing on that key (or a value is missing)."""
    def one(r, b, o):
        out = {}
        for k in FRACTION_KEYS:
            if r.get(k) is None or b.get(k) is None or o.get(k) is None:
                out[k] = None
            else:
                out[k] = _clean(saving_fraction(b[k], r[k], o[k]))
        return out

    return {"total": one(routine["total"], baseline["total"], optimal["total"]),
            "joints": {j: one(routine["joints"][j], baseline["joints"][j], optimal["joints"][j]) for j in JOINTS}}


def evaluate_optimum(model, config: dict, optimal, routine_metrics: dict, baseline_metrics: dict) -> dict:
    """Metrics of the optimal Motion and the saving fractions, to merge into a comparison's metrics."""
    ev = evaluate_motion(model, optimal, config)
    return {"optimal": ev.metrics, "saving_fraction": fractions(routine_metrics, baseline_metrics, ev.metrics),
            "saving_fraction_definition": "(baseline - routine) / (baseline - optimal): the share of the saving that "
                                          "the optimum shows possible which the routine achieves (1 = as good as the "
                                          "optimum, 0 = no better than the baseline)"}


def _f(x) -> str:
    return "n/a" if x is None else f"{x:.4g}"


def optimum_markdown(metrics: dict, la: str, lb: str) -> str:
    """A report section: baseline, routine and optimal side by side, with the fraction of the possible saving."""
    a, b, o, fr = metrics["routine"], metrics["baseline"], metrics["optimal"], metrics["saving_fraction"]
    lines = ["## Against the optimum", "",
             f"The optimal routine (`standup optimal`: least Eq. 8 lost energy on the same model, torso rule and "
             f"limits, solved by IPOPT) is evaluated the same way. Fraction = ({lb} - {la}) / ({lb} - optimal).", "",
             f"| joint | quantity | {lb} | {la} | optimal | fraction of possible saving |", "|---|---|---|---|---|---|"]
    names = {"lost_energy": "lost energy (Eq. 8)", "electrical_power_w": "electrical power (W)",
             "mean_abs_power_w": "mean |mech. power| (W)", "mean_abs_torque_nm": "mean |torque| (N m)"}
    for j in ("total", *JOINTS):
        ra, rb, ro = (m["total"] if j == "total" else m["joints"][j] for m in (a, b, o))
        rf = fr["total"] if j == "total" else fr["joints"][j]
        for k in FRACTION_KEYS:
            lines.append(f"| {j} | {names[k]} | {_f(rb.get(k))} | {_f(ra.get(k))} | {_f(ro.get(k))} | {_f(rf[k])} |")
    return "\n".join(lines) + "\n"
