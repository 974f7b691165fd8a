"""Send a checked route to a NAO over qi and record its joint sensors while it moves."""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field

import numpy as np

from standup import naoqi_export
from standup.exceptions import CheckFailed, InputError
from standup.route import Route
from standup.sensor_log import SensorLog

_ADDRESS = re.compile(r"^tcp://(?P<host>[A-Za-z0-9._-]+|\[[0-9A-Fa-f:]+\]):(?P<port>[0-9]{1,5})$")
SIDES = ("L", "R")
#: Joints recorded by --record: the commanded ones and RHipYawPitch (which follows LHipYawPitch).
RECORDED_JOINTS = naoqi_export.COMMANDED_JOINTS[:6] + ("RHipYawPitch",) + naoqi_export.COMMANDED_JOINTS[6:]
PITCH = ("AnklePitch", "KneePitch", "HipPitch")
SUFFIX = {"position": "Position/Sensor/Value", "current": "ElectricCurrent/Sensor/Value",
          "command": "Position/Actuator/Value"}


def parse_robot_address(text: str, option: str = "--robot", allow_any_port: bool = False) -> str:
    """Return ``text`` if it is an explicit ``tcp://host:port`` address; otherwise InputError naming
    ``option``. Port 0 (any free port) only with ``allow_any_port`` (for listening)."""
    m = _ADDRESS.match(text or "")
    if not m or not (0 if allow_any_port else 1) <= int(m["port"]) < 65536:
        raise InputError(option, f"'{text}' is not an explicit address of the form tcp://HOST:PORT "
                                    "(e.g. tcp://192.168.1.10:9559)")
    return text


def almemory_key(joint: str, quantity: str) -> str:
    return f"Device/SubDeviceList/{joint}/{SUFFIX[quantity]}"


#: NAO's DCM time (ms): the robot-side time of the sensor values read with it.
DCM_TIME_KEY = "DCM/Time"


def record_keys() -> list[str]:
    """ALMemory keys sampled by --record: the DCM time, then position, current and command of every
    recorded joint."""
    return [DCM_TIME_KEY] + [almemory_key(j, q) for j in RECORDED_JOINTS for q in ("position", "current", "command")]


@dataclass
class SendPlan:
    """Everything ``send`` would do, in order (what --dry-run prints)."""

    address: str
    stiffness: float
    posture: str
    posture_speed: float
    start_angles: dict
    call: dict  # angleInterpolation arguments
    duration_s: float
    record_keys: list = field(default_factory=list)
    record_period_s: float = 0.01

    @property
    def samples(self) -> int:
        """Samples recorded over the routine: one every period from its start, ``duration / period``."""
        return int(round(self.duration_s / self.record_period_s))


def plan_send(route: Route, model, config: dict, address: str, record: bool) -> SendPlan:
    """The calls that send a route (already checked) to the robot at ``address``."""
    c = config["send"]
    posture = config["checks"]["start_posture"]
    return SendPlan(parse_robot_address(address), c["stiffness"], naoqi_export.NAOQI_POSTURE.get(posture, posture),
                    c["posture_speed_fraction"], naoqi_export.start_angles(route, model),
                    naoqi_export.angle_interpolation_args(route, model), route.duration_s,
                    record_keys() if record else [], c["record_period_s"])


def describe_plan(plan: SendPlan) -> str:
    """Readable lines of the calls a plan makes."""
    call = plan.call
    times = call["timeLists"][0]
    lines = [f"connect to {plan.address}",
             f"ALMotion.setStiffnesses('Body', {plan.stiffness})",
             f"ALRobotPosture.goToPosture('{plan.posture}', {plan.posture_speed})",
             f"ALMotion.getAngles(names, True)  -> refuse unless every joint is within tolerance of {plan.posture}",
             f"ALMotion.angleInterpolation(names, angleLists, timeLists, True): {len(call['names'])} joints, "
             f"{len(times)} keyframes each, at {times[0]:.3f} .. {times[-1]:.3f} s",
             f"  {'joint':<13} {'start':>8} {'first key':>9} {'last key':>9} {'min':>8} {'max':>8}"]
    for name, keys in zip(call["names"], call["angleLists"]):
        lines.append(f"  {name:<13} {plan.start_angles[name]:8.4f} {keys[0]:9.4f} {keys[-1]:9.4f} "
                     f"{min(keys):8.4f} {max(keys):8.4f}")
    if plan.record_keys:
        lines.append(f"ALMemory.getListData({len(plan.record_keys)} keys) every {plan.record_period_s * 1000:g} ms, "
                     f"{plan.samples} samples, during the routine")
    return "\n".join(lines)


def connect(address: str, timeout_s: float):
    """A qi session connected to ``address`` (InputError if it cannot be reached).

    A plain TCP probe comes first, so an absent robot is reported without creating a qi session
    (a qi session whose connection failed can crash the process when it is destroyed)."""
    import socket

    import qi

    m = _ADDRESS.match(address)
    host = m["host"].strip("[]")
    try:
        socket.create_connection((host, int(m["port"])), timeout=timeout_s).close()
    except OSError as exc:
        raise InputError(address, f"cannot connect to the robot ({exc.strerror or exc})") from None
    session = qi.Session()
    try:
        session.connect(address)
    except RuntimeError as exc:
        raise InputError(address, f"cannot connect to the robot over qi ({str(exc).splitlines()[0]})") from None
    return session


def go_to_start(session, plan: SendPlan, tolerance_rad: float) -> dict:
    """Stiffen, go to the start posture, and verify with the joint sensors. Returns the measured
    angles; CheckFailed if a joint is farther than ``tolerance_rad`` from the start posture."""
    motion = session.service("ALMotion")
    posture = session.service("ALRobotPosture")
    motion.setStiffnesses("Body", float(plan.stiffness))
    posture.goToPosture(plan.posture, float(plan.posture_speed))
    names = list(plan.call["names"])
    measured = dict(zip(names, motion.getAngles(names, True)))
    worst = max(names, key=lambda n: abs(measured[n] - plan.start_angles[n]))
    off = abs(measured[worst] - plan.start_angles[worst])
    if off > tolerance_rad:
        raise CheckFailed(f"the robot is not at {plan.posture}: {worst} is {measured[worst]:.4f} rad, expected "
                          f"{plan.start_angles[worst]:.4f} (tolerance {tolerance_rad}); routine not sent")
    return measured


@dataclass
class Recording:
    """Raw samples of ALMemory keys: times (s from the routine's start) and values (N, keys)."""

    keys: list
    t: np.ndarray
    values: np.ndarray


def sample_memory(memory, keys: list, period_s: float, samples: int, on_first=None, progress=None,
                  clock=time.perf_counter) -> Recording:
    """Read ``keys`` with one getListData every ``period_s``, ``samples`` times; ``on_first()`` runs
    right after the first read (to start the motion). Deadlines count from the first read's answer; each
    sample's time is the middle of its call; a late sample is taken as soon as a quarter period has
    passed since the previous read, never skipped.
    ``progress()`` runs after every sample."""
    t = np.empty(samples)
    values = np.empty((samples, len(keys)))
    t0 = None
    last = -np.inf
    for k in range(samples):
        if t0 is not None:
            # Catch up after a stall, but keep reads a quarter period apart (distinct robot cycles).
            wait = max(t0 + k * period_s, last + 0.25 * period_s) - clock()
            if wait > 0:
                time.sleep(wait)
        before = last = clock()
        values[k] = memory.getListData(keys)
        after = clock()
        if t0 is None:  # the first read may wait for the robot; the schedule starts when it answers
            t0 = after
            if on_first is not None:
                on_first()
        t[k] = 0.5 * (before + after) - t0
        if progress is not None:
            progress()
    return Recording(list(keys), t, values)


def recording_to_log(rec: Recording) -> tuple[SensorLog, int]:
    """A sensor log (``standup.sensor_log``) of a recording and the number of samples dropped.

    The pitch joints become channels, the other joints passed-over ALMemory columns. When the
    robot's DCM time was read, it is the log's time (s): the values belong to that DCM cycle, not
    to the moment the client's call returned; a sample that repeats the previous one's DCM time
    (two reads within one cycle) is the same measurement and is dropped."""
    t, values = rec.t, rec.values
    keys = list(rec.keys)
    if DCM_TIME_KEY in keys:
        k = keys.index(DCM_TIME_KEY)
        dcm = values[:, k] / 1000.0
        keep = np.concatenate([[True], np.diff(dcm) > 0])
        t, values = dcm[keep] - dcm[0], values[keep]
        values = np.delete(values, k, axis=1)
        keys.pop(k)
    dropped = len(rec.t) - len(t)
    channels, extra = {}, {}
    for i, key in enumerate(keys):
        joint = key.split("/")[2]
        quantity = next(q for q, s in SUFFIX.items() if key.endswith(s))
        if joint[:1] in SIDES and joint[1:] in PITCH:
            channels[f"{joint}_{quantity}"] = values[:, i]
        else:
            extra[key] = values[:, i]
    return SensorLog(t, channels, extra), dropped


def run_routine(session, plan: SendPlan, progress=None) -> Recording | None:
    """Play the routine (blocking); with record keys, sample them during it. Returns the recording."""
    motion = session.service("ALMotion")
    memory = session.service("ALMemory") if plan.record_keys else None
    call = plan.call
    if memory is not None:
        memory.getListData(plan.record_keys)  # fail on a missing key before the robot moves
    started = []

    def start():
        started.append(motion.angleInterpolation(call["names"], call["angleLists"], call["timeLists"],
                                                 call["isAbsolute"], _async=True))

    start()
    recording = None
    if memory is not None:  # deadlines from the first read, which the robot answers once the motion started
        recording = sample_memory(memory, plan.record_keys, plan.record_period_s, plan.samples, progress=progress)
    started[0].value()
    return recording
