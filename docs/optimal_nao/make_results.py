"""Regenerate docs/optimal_nao/: the energy optimum of the bundled NAO (4 s, default configuration),
with and without the motors' torque-speed envelope, and the stock reconstructions beside it.

    .venv/bin/python docs/optimal_nao/make_results.py     # a few minutes; writes results.json, routes

The optimum tables of docs/results/optimum.md are ``markdown_tables(results)``, written there by
docs/results_block.py; tests/test_readme_results.py checks that the page holds exactly them and that a
fresh solve still gives the feasible optimum of results.json.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _route_entry(model, config, route, solver=None) -> dict:
    """What the results page says about one route: `standup evaluate`'s totals, the check, the motor usage."""
    from standup.evaluate.checks import check_route
    from standup.evaluate.energy import evaluate_motion, motion_from_route
    from standup.optimal.summary import route_usage

    m = evaluate_motion(model, motion_from_route(route, config), config).metrics
    report = check_route(route, model, config)
    entry = {
        "evaluate": {"lost_energy": {j: m["joints"][j]["lost_energy"] for j in ("ankle", "knee", "hip")}
                     | {"total": m["total"]["lost_energy"]},
                     "electrical_power_w": m["total"]["electrical_power_w"],
                     "electrical_power_per_motor_w": m["total"]["electrical_power_per_motor_w"],
                     "differentiation": m["differentiation"]["method"]},
        "check_passed": report.passed,
        "check_failed": [r.name for r in report.failed],
        "peak_usage": float(route_usage(route, model, config).max()),
        "peak_usage_efficiency_1": float(route_usage(route, model, config, 1.0).max()),
    }
    if solver is not None:
        entry["solver"] = solver
    return entry


def _solve(model, config, objective, envelope=True):
    """(OptimalResult, solver-grid summary) of one optimum; ``envelope=False`` drops the motor line
    and the servo constraints (the optimum as it was before the envelope, for comparison only)."""
    from standup.optimal.constraints import problem_bounds
    from standup.optimal.objectives import ElectricalObjective, electrical_power_of
    from standup.optimal.problem import StandUpProblem
    from standup.optimal.solve import executed_cost_view, solve, solve_checked
    from standup.optimal.views import executed_maps

    o = config.optimal
    problem = StandUpProblem(model, o.duration_s, int(round(o.duration_s / o.knot_spacing_s)),
                             o.sample_dt_s, o.route_dt_s)
    bounds = problem_bounds(model, config)
    if not envelope:
        bounds = dataclasses.replace(bounds, usage_max=math.inf)
    electrical = ElectricalObjective.from_config(config) if objective == "electrical" else None
    if envelope:  # inside the check's limits, what the joints execute too, at every servo step
        x0 = solve_checked(problem, bounds, o, config, "lost-energy").x if objective == "electrical" else None
        result = solve_checked(problem, bounds, o, config, objective, electrical=electrical, x0=x0)
    else:  # the cost still integrates what standup evaluate measures ([evaluation] route_motion)
        cost_view = (executed_cost_view(problem, config, executed_maps(problem, config))
                     if config.evaluation.route_motion == "executed" else None)
        x0 = solve(problem, bounds, o, "lost-energy", cost_view=cost_view).x if objective == "electrical" else None
        result = solve(problem, bounds, o, objective, electrical=electrical, x0=x0, cost_view=cost_view)
    assert result.success, result.status
    power = electrical_power_of(config, result.torques, result.trajectory.qd)
    solver = {"status": result.status, "lost_energy_total": float(result.lost_energy.sum()),
              "electrical_power_w": float((result.cost_problem or problem).weights @ power / problem.duration_s)}
    return result, solver


def make(out: Path = HERE) -> dict:
    from standup.config.load import load_config
    from standup.evaluate.comparison import stock_reconstructions
    from standup.model.route import write_route_csv
    from standup.model.sagittal import SagittalModel

    model, config = SagittalModel(), load_config()
    results = {"config": {"gear_efficiency": config.electrical.gear_efficiency,
                          "headroom": config.optimal.headroom,
                          "zmp_headroom_m": config.optimal.zmp_headroom_m,
                          "knot_spacing_s": config.optimal.knot_spacing_s}, "routes": {}}
    for name, route in stock_reconstructions(model, config).items():
        results["routes"][f"stock_{name}"] = _route_entry(model, config, route)
    from standup.evaluate.energy import as_commanded

    for name, objective, envelope, solved_for in (
            ("optimal_lost_energy", "lost-energy", True, config),
            ("optimal_electrical", "electrical", True, config),
            ("optimal_lost_energy_without_envelope", "lost-energy", False, config),
            # the optimum of the route read as the motion (the yardstick before routes were evaluated as
            # executed), evaluated like every other route: as the joints execute it
            ("optimal_lost_energy_of_the_route_as_motion", "lost-energy", True, as_commanded(config))):
        result, solver = _solve(model, solved_for, objective, envelope)
        write_route_csv(out / f"route_{name}.csv", result.route)
        results["routes"][name] = _route_entry(model, config, result.route, solver)
    (out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    return results


ROWS = (("stock_minimum_jerk", "stock, minimum-jerk reconstruction"),
        ("stock_via_standinit", "stock, via StandInit"),
        ("optimal_lost_energy_without_envelope", "optimal (lost energy) without the motor envelope"),
        ("optimal_lost_energy", "**optimal (lost energy), feasible**"),
        ("optimal_electrical", "optimal (electrical), feasible"),
        ("optimal_lost_energy_of_the_route_as_motion", "optimal (lost energy) of the route read as the motion"))


def markdown_tables(results: dict) -> str:
    """The results page's table of the optimum against stock, from results.json."""
    lines = ["| routine (`standup evaluate`) | lost energy: ankle | knee | hip | total | electrical power, merged "
             "joints (W) | per motor (W) | peak motor usage (efficiency 0.7 / 1) | `standup check` |",
             "|---|---|---|---|---|---|---|---|---|"]
    for key, label in ROWS:
        r = results["routes"][key]
        e = r["evaluate"]
        le = e["lost_energy"]
        verdict = "passes" if r["check_passed"] else "fails " + ", ".join(r["check_failed"])
        lines.append(f"| {label} | {le['ankle']:.3f} | {le['knee']:.3f} | {le['hip']:.3f} | {le['total']:.3f} | "
                     f"{e['electrical_power_w']:.2f} | {e['electrical_power_per_motor_w']:.2f} | "
                     f"{r['peak_usage']:.3f} / {r['peak_usage_efficiency_1']:.3f} | {verdict} |")
    lines += ["", "| optimum, its solver's own cost (of the motion it optimises) | lost energy | electrical power (W) |",
              "|---|---|---|"]
    for key, label in ROWS[2:]:
        s = results["routes"][key]["solver"]
        lines.append(f"| {label} | {s['lost_energy_total']:.4f} | {s['electrical_power_w']:.2f} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    res = make()
    sys.stdout.write(markdown_tables(res))
