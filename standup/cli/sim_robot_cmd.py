"""``standup sim-robot``: a simulated NAO (ALMotion, ALRobotPosture, ALMemory) served over qi."""

from __future__ import annotations

import signal
import sys
import threading

from standup.config import load_config
from standup.exceptions import InputError
from standup.model import SagittalModel
from standup.robot_client import parse_robot_address


def add_parser(sub) -> None:
    p = sub.add_parser("sim-robot", help="serve a simulated NAO over qi (for send --record without a robot)")
    p.add_argument("--listen", required=True, metavar="tcp://127.0.0.1:PORT", help="address to listen on (port 0: any free port)")
    p.add_argument("--urdf", help="a sagittal URDF (default: the bundled NAO)")
    p.add_argument("--config", help="TOML overlay of the defaults ([motor], [electrical], [sim_robot])")
    p.set_defaults(func=run)


def run(args) -> int:
    from standup.electrical import DCMotorModel
    from standup.sim_robot import SimulatedNao, serve

    address = parse_robot_address(args.listen, "--listen", allow_any_port=True)
    config = load_config(args.config)
    model = SagittalModel(args.urdf)
    robot = SimulatedNao(model, config, DCMotorModel.from_config(config))
    try:
        session, url = serve(robot, address)
    except RuntimeError as exc:
        raise InputError("--listen", f"cannot listen on {address} ({str(exc).splitlines()[0]})") from None
    print(f"simulated NAO listening on {url} (ALMotion, ALRobotPosture, ALMemory); Ctrl-C to stop", flush=True)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    try:
        while not stop.wait(0.2):
            pass
    except KeyboardInterrupt:
        pass
    session.close()
    print("simulated NAO stopped", file=sys.stderr)
    return 0
