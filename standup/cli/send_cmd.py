"""``standup send``: check a route, put the robot in its start posture, play the route, record sensors."""

from __future__ import annotations

import sys

from tqdm import tqdm

from standup import robot_client
from standup.checks import format_report
from standup.cli.check_cmd import load_and_check
from standup.sensor_log import write_sensor_log_csv


def add_parser(sub) -> None:
    p = sub.add_parser("send", help="send a route that passes check to a NAO over qi (optionally record its sensors)")
    p.add_argument("route", metavar="ROUTE.csv", help="route CSV (t,ankle,knee,hip)")
    p.add_argument("--robot", required=True, metavar="tcp://HOST:9559", help="the robot's explicit qi address")
    p.add_argument("--record", metavar="LOG.csv", help="sample joint positions and currents every 10 ms into this sensor log")
    p.add_argument("--dry-run", action="store_true", help="print what would be sent, connect to nothing")
    p.add_argument("--urdf", help="a sagittal URDF (default: the bundled NAO)")
    p.add_argument("--config", help="TOML overlay of the defaults ([checks], [send])")
    p.set_defaults(func=run)


def run(args) -> int:
    address = robot_client.parse_robot_address(args.robot)
    route, model, config, report = load_and_check(args.route, args.urdf, args.config)
    if not report.passed:
        print(format_report(report), file=sys.stderr)
        print(f"standup send: {args.route} fails its checks; nothing sent", file=sys.stderr)
        return 1
    plan = robot_client.plan_send(route, model, config, address, record=bool(args.record))
    if args.dry_run:
        print("dry run: all checks passed; would send:")
        print(robot_client.describe_plan(plan))
        return 0
    c = config["send"]
    session = robot_client.connect(address, c["connect_timeout_s"])
    try:
        print(f"connected to {address}; going to {plan.posture}", file=sys.stderr)
        robot_client.go_to_start(session, plan, c["start_tolerance_rad"])
        print(f"playing {route.duration_s:.3f} s routine", file=sys.stderr)
        with tqdm(total=plan.samples if plan.record_keys else None, desc="recording" if plan.record_keys else "playing",
                  unit="sample", file=sys.stderr, leave=False, disable=not plan.record_keys) as bar:
            recording = robot_client.run_routine(session, plan, progress=bar.update)
    finally:
        session.close()
    if recording is not None:
        log, dropped = robot_client.recording_to_log(recording)
        write_sensor_log_csv(args.record, log)
        steps = log.t[1:] - log.t[:-1]
        print(f"recorded {len(log.t)} samples over {log.t[-1] - log.t[0]:.3f} s (period {steps.mean() * 1000:.2f} ms "
              f"mean, {steps.max() * 1000:.2f} ms max{f', {dropped} repeated sample(s) dropped' if dropped else ''}) "
              f"into {args.record}")
    print("routine sent")
    return 0
