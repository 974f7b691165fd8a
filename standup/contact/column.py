"""The MuJoCo column of ``standup reproduce``: each routine's contact-simulation verdict and Eq. 6-8 figures."""

from __future__ import annotations

from pathlib import Path

from standup.config.sections import Config
from standup.io.exceptions import CheckFailed, InputError

ROUTINES = ("stock", "learned", "optimal")
KEYS = ("mean_abs_power_w", "lost_energy")


def mujoco_column(model, config: Config, learned_route, out_dir: str | Path, notes: list[str]) -> dict:
    """Simulate the stock routine, the learned 4 s routine and the optimum (when it solves) in
    MuJoCo; write each run's files under ``out_dir/<routine>/`` and return, per routine, its verdict
    and MuJoCo/evaluate totals. Without the ``mujoco`` package: ``{"available": False, ...}`` and
    a note (reproduce does not need it)."""
    try:
        from standup.contact.model import require_mujoco

        require_mujoco()
    except InputError as exc:
        notes.append(f"no MuJoCo column: {exc.problem}")
        return {"available": False, "note": exc.problem}
    from standup.contact.files import write_outputs
    from standup.contact.simulation import simulate
    from standup.evaluate.routines import stock_routine
    from standup.io.files import prepare_out_dir
    from standup.optimal.column import solve_optimal_route

    ev = config.evaluation
    routes = {"stock": stock_routine(model, ev.routine_duration_s, ev.dt_s), "learned": learned_route}
    try:
        routes["optimal"] = solve_optimal_route(model, config, ev.routine_duration_s)
    except (CheckFailed, InputError) as exc:
        notes.append(f"no optimal routine in the MuJoCo column: {exc}")
    column = {"available": True, "routines": {}}
    for name, route in routes.items():
        result = simulate(model, route, config)
        out = prepare_out_dir(Path(out_dir) / name, force=True)
        write_outputs(out, model, f"({name} routine)", result.record, result.verdict, result.agreement,
                      result.evaluation, result.zmp_simulated, config)
        energy = result.agreement["energy"]["total"]
        column["routines"][name] = {"verdict": result.verdict.name, "reasons": result.verdict.reasons,
                                    "energy": {k: energy[k] for k in KEYS},
                                    "cop_vs_zmp": result.agreement["cop_vs_zmp"]}
        if not result.verdict.stood:
            notes.append(f"MuJoCo: the {name} routine {result.verdict.name} ({'; '.join(result.verdict.reasons)})")
    return column


def _f(x, spec=".4g") -> str:
    return "n/a" if x is None else format(x, spec)


def mujoco_markdown(column: dict) -> str:
    """The report's section: one column per routine (verdict, Eq. 6 and Eq. 8 from MuJoCo and from evaluate)."""
    lines = ["## Contact simulation (MuJoCo)", ""]
    if not column.get("available"):
        return "\n".join(lines + [f"Not run: {column.get('note', 'MuJoCo is not installed')}.", ""])
    names = [n for n in ROUTINES if n in column["routines"]]
    rows = column["routines"]
    lines += ["Each routine replayed by `standup simulate` (free foot on the floor, NAO's servos and motor "
              "model, torque-speed envelope); files under `simulate/<routine>/`.", "",
              "| quantity | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|",
              "| MuJoCo verdict | " + " | ".join(rows[n]["verdict"] for n in names) + " |"]
    labels = {"mean_abs_power_w": "mean abs mech. power, Eq. 6 (W)", "lost_energy": "lost energy, Eq. 8"}
    for k in KEYS:
        lines.append(f"| {labels[k]}, MuJoCo | " + " | ".join(_f(rows[n]["energy"][k]["mujoco"]) for n in names) + " |")
        lines.append(f"| {labels[k]}, evaluate | " + " | ".join(_f(rows[n]["energy"][k]["evaluate"]) for n in names) + " |")
        lines.append(f"| {labels[k]}, MuJoCo - evaluate (%) | "
                     + " | ".join(_f(rows[n]["energy"][k]["diff_pct"], "+.1f") for n in names) + " |")
    lines.append("| CoP vs our ZMP, rms (mm) | " + " | ".join(
        _f(None if rows[n]["cop_vs_zmp"]["rms_diff_route_m"] is None else rows[n]["cop_vs_zmp"]["rms_diff_route_m"] * 1000,
           ".2f") for n in names) + " |")
    return "\n".join(lines + [""])
