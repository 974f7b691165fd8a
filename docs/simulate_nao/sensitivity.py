"""The energy optimum in MuJoCo under the contact simulation's own parameters, which no NAO source gives:
the sole contact's time constant, the servos' PD bandwidth and the rotors' inertia (`[simulate]`). Runs
`standup simulate docs/optimal_nao/route_optimal_lost_energy.csv` once per combination, from the repository
root's .venv, and writes docs/simulate_nao/sensitivity.json (then run docs/results_block.py):

    .venv/bin/python docs/simulate_nao/sensitivity.py

It shows how far issue 16's agreement figures for the optimum (Eq. 6, Eq. 8, the centre of pressure) move
with those parameters, which a measurement on a NAO would have to settle.
"""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
ROUTE = ROOT / "docs" / "optimal_nao" / "route_optimal_lost_energy.csv"
OUT = HERE / "sensitivity.json"
#: The values tried, each on both sides of its [simulate] default (0.02 s, 30 Hz, 0.01 kg m^2) inside the ranges
#: sections.py allows: a softer and a stiffer contact (MuJoCo's time constant; 0.005 s is 25 physics steps), a
#: softer and a stiffer servo (PD bandwidth) and lighter and heavier rotors (half and twice the estimate); their
#: product. SINGLES: one more parameter at a time on the defaults (the servos' damping ratio both ways).
GRID = {"contact_timeconst_s": (0.02, 0.05, 0.005), "servo_bandwidth_hz": (30.0, 15.0, 60.0),
        "rotor_inertia_kg_m2": (0.01, 0.005, 0.02)}
SINGLES = ({"servo_damping_ratio": 0.5}, {"servo_damping_ratio": 2.0})


def row(params: dict, summary: dict) -> dict:
    """One combination's verdict and agreement figures from its summary.json (%, m, s)."""
    a = summary["agreement"]
    energy, cop = a["energy"]["total"], a["cop_vs_zmp"]
    return {"params": params, "verdict": summary["verdict"],
            "eq6_diff_pct": energy["mean_abs_power_w"]["diff_pct"], "eq8_diff_pct": energy["lost_energy"]["diff_pct"],
            "cop_max_abs_diff_m": cop["max_abs_diff_route_m"], "cop_max_abs_diff_at_s": cop["max_abs_diff_route_at_s"],
            "cop_rms_diff_m": cop["rms_diff_route_m"]}


def run(params: dict, work: Path) -> dict:
    """`standup simulate` of the optimum with ``params`` overlaid on [simulate]; its summary.json."""
    name = "_".join(f"{v:g}" for v in params.values())
    overlay = work / f"{name}.toml"
    overlay.write_text("[simulate]\n" + "".join(f"{k} = {v!r}\n" for k, v in params.items()))
    out = work / name
    code = subprocess.run([str(ROOT / ".venv" / "bin" / "standup"), "simulate", str(ROUTE), "--config", str(overlay),
                           "--out", str(out)], capture_output=True, text=True, check=False).returncode
    if code > 1:  # 1 is a verdict other than stood, still a result
        raise SystemExit(f"standup simulate with {params} failed (exit {code})")
    return json.loads((out / "summary.json").read_text())


def code_version() -> str:
    """The checkout's commit, with "+changes" when standup/ or urdf/ differs from it."""
    def git(*args):
        return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True, check=True).stdout.strip()

    return git("rev-parse", "HEAD") + ("+changes" if git("status", "--porcelain", "--", "standup", "urdf") else "")


def main() -> int:
    combos = [dict(zip(GRID, values)) for values in itertools.product(*GRID.values())]
    combos += [{**dict(zip(GRID, (v[0] for v in GRID.values()))), **single} for single in SINGLES]
    rows = []
    with tempfile.TemporaryDirectory(prefix="standup_sensitivity_") as tmp:
        for k, params in enumerate(combos, 1):
            print(f"[{k}/{len(combos)}] {params}", file=sys.stderr, flush=True)
            rows.append(row(params, run(params, Path(tmp))))
    OUT.write_text(json.dumps({"definition": "standup simulate of docs/optimal_nao/route_optimal_lost_energy.csv "
                                             "with [simulate] overlaid by params; agreement against standup evaluate",
                               "route": str(ROUTE.relative_to(ROOT)), "code_version": code_version(),
                               "rows": rows}, indent=1) + "\n")
    print(f"wrote {OUT} ({len(rows)} runs)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
