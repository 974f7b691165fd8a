"""``standup identify``: fit each joint's motor model (w, zeta) from a sensor log; write a motor TOML."""

from __future__ import annotations

import sys

from tqdm import tqdm

from standup.config import load_config
from standup.files import atomic_write_text
from standup.identify import JOINTS, identify_log, motor_toml
from standup.sensor_log import read_sensor_log


def add_parser(sub) -> None:
    p = sub.add_parser("identify", help="identify the joints' second-order motor models from a sensor log")
    p.add_argument("log", metavar="LOG.csv", help="sensor log with commanded and measured positions")
    p.add_argument("--out", metavar="motor.toml", help="write the [motor.<joint>] configuration here (loadable by --config)")
    p.add_argument("--config", help="TOML overlay of the defaults ([identify] section)")
    p.set_defaults(func=run)


def run(args) -> int:
    config = load_config(args.config)
    log = read_sensor_log(args.log)
    with tqdm(total=len(JOINTS), desc="identify", unit="joint", file=sys.stderr, leave=False) as bar:
        fits = identify_log(log, config, progress=lambda _: bar.update())
    print(f"{'joint':<6} {'omega_s':>10} {'zeta':>8} {'rms rad':>10} {'fit %':>7} {'se w %':>7} {'se zeta %':>9}")
    for f in fits:
        print(f"{f.joint:<6} {f.omega_s:10.5g} {f.zeta:8.4g} {f.rms_error_rad:10.3g} {f.fit_percent:7.2f} "
              f"{100 * f.omega_rel_std:7.2g} {100 * f.zeta_rel_std:9.2g}")
    text = motor_toml(fits, args.log)
    if args.out:
        atomic_write_text(args.out, text)
        print(f"wrote {args.out}")
    return 0
