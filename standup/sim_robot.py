"""A simulated NAO served over qi: ALMotion, ALRobotPosture and ALMemory backed by the motor model.

The robot's twelve leg joints follow their commands through the identified second-order motor
model (``standup.motor``), stepped in real time; the joint torques of the sagittal model (RNEA)
and a DC motor model (``standup.electrical``) give each motor's electric current. ALMemory serves
``Device/SubDeviceList/<Joint>/Position/Sensor/Value`` (measured angle),
``.../Position/Actuator/Value`` (the command) and ``.../ElectricCurrent/Sensor/Value`` (current).
"""

from __future__ import annotations

import threading
import time

import numpy as np
from scipy.interpolate import PchipInterpolator

from standup import naoqi_joints
from standup.motor import JointMotor

SIDES = ("L", "R")
LEG_JOINTS = ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")
#: NAO's leg joints, the ones this robot simulates (ALMemory device names).
JOINTS = tuple(s + j for s in SIDES for j in LEG_JOINTS)
#: Which motor model ([motor.<joint>]) drives each NAO leg joint: the pitch joints their planar
#: joint's; HipYawPitch and HipRoll the hip's, AnkleRoll the ankle's (the paper identified only
#: the three pitch motors).
MOTOR_OF = {"HipYawPitch": "hip", "HipRoll": "hip", "HipPitch": "hip", "KneePitch": "knee",
            "AnklePitch": "ankle", "AnkleRoll": "ankle"}
#: Joint groups that ALMotion accepts in place of names.
GROUPS = {"Body": JOINTS, "Legs": JOINTS, "LLeg": JOINTS[:6], "RLeg": JOINTS[6:], "Joints": JOINTS}
PREFIX = "Device/SubDeviceList/"
#: NAO's DCM time (ms since the robot started); here the simulated time of the values served.
DCM_TIME_KEY = "DCM/Time"
KEY_SUFFIX = {"Position/Sensor/Value": "position", "Position/Actuator/Value": "command",
              "ElectricCurrent/Sensor/Value": "current", "Stiffness/Actuator/Value": "stiffness"}


def almemory_key(joint: str, quantity: str) -> str:
    """ALMemory key of a joint's quantity ('position', 'command', 'current')."""
    suffix = {v: k for k, v in KEY_SUFFIX.items()}[quantity]
    return f"{PREFIX}{joint}/{suffix}"


def nao_posture(model, name: str) -> dict[str, float]:
    """The 12 leg joint angles (rad) of the model's posture ``name`` ('crouch', 'stand')."""
    angles = naoqi_joints.nao_leg_angles(model, model.posture(name))
    return {j: float(angles[j]) for j in JOINTS}


class SimulatedNao:
    """The leg joints of a NAO and their motors, stepped in real time.

    ``step_s``: motor model step (the command is held over each step). ``clock``: a monotonic
    time source in s. Sensor noise (``[sim_robot] position_noise_rad``, ``current_noise_a``) is
    Gaussian, from ``noise_seed``. ``dc_motor``: a ``standup.electrical.DCMotorModel`` whose
    ``motor_current(joint torque, joint speed)`` gives one motor's current.
    """

    def __init__(self, model, config: dict, dc_motor, clock=time.monotonic):
        c = config["sim_robot"]
        self.model = model
        self.step_s = c["step_s"]
        self.clock = clock
        self.dc_motor = dc_motor
        self.position_noise_rad = c["position_noise_rad"]
        self.current_noise_a = c["current_noise_a"]
        self.rng = np.random.default_rng(c["noise_seed"])
        mats = []
        motors = config["motor"]
        for j in JOINTS:
            m = motors[MOTOR_OF[j[1:]]]
            mats.append(JointMotor(m["omega_s"], m["zeta"]).discretize(self.step_s))
        self.ad = np.array([m[0] for m in mats])
        self.bd = np.array([m[1] for m in mats])
        self.a_cont = np.array([JointMotor(motors[MOTOR_OF[j[1:]]]["omega_s"], motors[MOTOR_OF[j[1:]]]["zeta"])
                                .state_matrices()[0][1] for j in JOINTS])
        self.b_cont = np.array([1.0 / motors[MOTOR_OF[j[1:]]]["omega_s"] ** 2 for j in JOINTS])
        start = nao_posture(model, c["initial_posture"])
        self.q = np.array([start[j] for j in JOINTS])
        self.v = np.zeros(len(JOINTS))
        self.acc = np.zeros(len(JOINTS))
        self.command = self.q.copy()
        self.stiffness = np.full(len(JOINTS), c["initial_stiffness"])
        self.sim_time = self.clock()
        self.boot_time = self.sim_time
        self.lock = threading.RLock()
        self._trajectory = None  # (t0, end, index array, interpolator) of the running motion
        self.received: list[dict] = []  # every motion call, for inspection

    # ------------------------------------------------------------ stepping
    def _command_at(self, t: float) -> np.ndarray:
        cmd = self.command.copy()
        if self._trajectory is not None:
            t0, end, idx, interp = self._trajectory
            cmd[idx] = interp(min(max(t - t0, 0.0), end))
        return cmd

    def advance(self, now: float | None = None) -> None:
        """Step the motors up to ``now`` (default: the clock), holding each step's command."""
        now = self.clock() if now is None else now
        with self.lock:
            while self.sim_time + self.step_s <= now:
                # Hold the command of the step's midpoint: second-order accurate for a smooth command.
                u = self._command_at(self.sim_time + 0.5 * self.step_s)
                u = np.where(self.stiffness > 0, u, self.q)  # a limp joint does not follow
                x = np.einsum("jik,jk->ji", self.ad, np.stack([self.q, self.v], axis=-1)) + self.bd * u[:, None]
                self.q, self.v = x[:, 0], x[:, 1]
                self.sim_time += self.step_s
                held = np.where(self.stiffness > 0, self._command_at(self.sim_time), self.q)
                self.command = held
                self.acc = self.a_cont[:, 0] * self.q + self.a_cont[:, 1] * self.v + self.b_cont * held
            if self._trajectory is not None and self.sim_time > self._trajectory[0] + self._trajectory[1]:
                self.command = self._command_at(self.sim_time)
                self._trajectory = None

    # -------------------------------------------------------------- motions
    def start_motion(self, names, keys: list[np.ndarray], times: list[np.ndarray], call: str = "angleInterpolation") -> float:
        """Start interpolating joints ``names`` through keyframes (angle lists, time lists in s from
        now), from their current command, with a shape-preserving cubic (PCHIP). Returns the
        duration (s). Joints without stiffness do not move."""
        names, keys, times = list(names), list(keys), list(times)
        self.received.append({"call": call, "names": list(names), "keys": [list(map(float, k)) for k in keys],
                              "times": [list(map(float, t)) for t in times]})
        if "LHipYawPitch" in names and "RHipYawPitch" not in names:  # one motor on NAO: R follows L
            k = names.index("LHipYawPitch")
            names.append("RHipYawPitch"), keys.append(keys[k]), times.append(times[k])
        with self.lock:
            self.advance()
            current = self._command_at(self.sim_time)
        idx = np.array([JOINTS.index(n) for n in names])
        end = max(float(t[-1]) for t in times)
        grid = np.unique(np.concatenate([[0.0], *[np.asarray(t, float) for t in times]]))
        table = np.empty((len(grid), len(idx)))
        with self.lock:
            for col, (i, k, t) in enumerate(zip(idx, keys, times)):
                knots_t = np.concatenate([[0.0], np.asarray(t, float)])
                knots_q = np.concatenate([[current[i]], np.asarray(k, float)])
                table[:, col] = PchipInterpolator(knots_t, knots_q, extrapolate=True)(np.minimum(grid, knots_t[-1]))
            self._trajectory = (self.sim_time, end, idx, PchipInterpolator(grid, table, axis=0, extrapolate=True))
            return end

    def busy(self) -> bool:
        with self.lock:
            self.advance()
            return self._trajectory is not None

    # -------------------------------------------------------------- sensors
    def planar_state(self):
        """Planar (q, v, a) of the sagittal model from both legs' pitch joints (left/right averaged)."""
        def mean(arr, joint):
            return 0.5 * (arr[JOINTS.index("L" + joint)] + arr[JOINTS.index("R" + joint)])
        nao = np.array([[mean(x, j) for j in ("AnklePitch", "KneePitch", "HipPitch")] for x in (self.q, self.v, self.acc)])
        q = naoqi_joints.planar_from_nao(self.model, nao[0])
        # The hip offset moves with the Crouch->Stand progress; differentiate it numerically.
        h = 1e-6
        dq = naoqi_joints.planar_from_nao(self.model, nao[0] + h * nao[1]) - q
        v = nao[1].copy()
        v[2] = dq[2] / h
        return q, v, nao[2]

    def currents(self) -> np.ndarray:
        """Electric current (A) of each joint's motor: the pitch joints from their merged joint's
        RNEA torque (shared by the two legs' motors), the others from zero load torque."""
        q, v, a = self.planar_state()
        tau = self.model.rnea(q, v, a)
        per_joint = np.zeros(len(JOINTS))
        for side in SIDES:
            for p, joint in enumerate(("AnklePitch", "KneePitch", "HipPitch")):
                per_joint[JOINTS.index(side + joint)] = tau[p]
        return np.asarray(self.dc_motor.motor_current(per_joint, self.v), dtype=float)

    def read(self, joints, quantity: str, noisy: bool = True, advance: bool = True) -> np.ndarray:
        """Values of ``quantity`` ('position', 'command', 'current', 'stiffness') of ``joints`` now
        (``advance``) or at the last step (to read several quantities of one instant)."""
        with self.lock:
            if advance:
                self.advance()
            idx = [JOINTS.index(j) for j in joints]
            if quantity == "position":
                out = self.q[idx].copy()
                if noisy and self.position_noise_rad > 0:
                    out += self.rng.normal(0.0, self.position_noise_rad, len(idx))
            elif quantity == "command":
                out = self.command[idx].copy()
            elif quantity == "stiffness":
                out = self.stiffness[idx].copy()
            else:
                out = self.currents()[idx]
                if noisy and self.current_noise_a > 0:
                    out += self.rng.normal(0.0, self.current_noise_a, len(idx))
            return out


def joint_names(names) -> list[str]:
    """Expand ALMotion's names argument (a name, a group such as 'Body', or a list) to leg joints."""
    if isinstance(names, str):
        names = [names]
    out = []
    for n in names:
        if n in GROUPS:
            out.extend(GROUPS[n])
        elif n in JOINTS:
            out.append(n)
        else:
            raise RuntimeError(f"ALMotion (simulated): unknown joint or group '{n}'")
    return out


def _lists(value, count: int) -> list[list[float]]:
    """ALMotion's angle/time argument: a number, a list (one per joint, or keyframes of one joint),
    or a list of lists, as one list of floats per joint."""
    if isinstance(value, (int, float)):
        return [[float(value)] for _ in range(count)]
    value = list(value)
    if value and all(isinstance(v, (list, tuple)) for v in value):
        return [[float(x) for x in v] for v in value]
    if count == 1:
        return [[float(x) for x in value]]
    return [[float(x)] for x in value]


class ALMotion:
    """The simulated ALMotion service (a subset of NAOqi's API, same signatures)."""

    __qi_threading__ = "multi"  # what @qi.multiThreaded() sets: calls may overlap (reads during a motion)

    def __init__(self, robot: SimulatedNao):
        self.robot = robot  # (qi binds every callable attribute as a method: keep only data here)

    def _wait(self):
        while self.robot.busy():
            time.sleep(self.robot.step_s)

    def angleInterpolation(self, names, angleLists, timeLists, isAbsolute):
        """Move joints through keyframes (rad) at times (s from now); blocks until done."""
        joints = joint_names(names)
        angles, times = _lists(angleLists, len(joints)), _lists(timeLists, len(joints))
        if len(angles) != len(joints) or len(times) != len(joints):
            raise RuntimeError("ALMotion (simulated): angleLists and timeLists need one entry per joint")
        for a, t in zip(angles, times):
            if len(a) != len(t) or not t or t[0] <= 0 or np.any(np.diff(t) <= 0):
                raise RuntimeError("ALMotion (simulated): each joint needs as many angles as times, "
                                   "times positive and strictly increasing")
        if not isAbsolute:
            now = self.robot.read(joints, "command")
            angles = [list(np.asarray(a) + now[i]) for i, a in enumerate(angles)]
        self.robot.start_motion(joints, [np.asarray(a) for a in angles], [np.asarray(t) for t in times])
        self._wait()

    def setStiffnesses(self, names, stiffnesses):
        """Set joint stiffness in [0, 1]; a joint with zero stiffness does not follow commands."""
        joints = joint_names(names)
        values = _lists(stiffnesses, len(joints))
        with self.robot.lock:
            self.robot.advance()
            for j, v in zip(joints, values):
                self.robot.stiffness[JOINTS.index(j)] = min(max(v[0], 0.0), 1.0)

    def getStiffnesses(self, names):
        return [float(x) for x in self.robot.read(joint_names(names), "stiffness")]

    def getAngles(self, names, useSensors):
        """Joint angles (rad): measured (``useSensors``) or commanded."""
        joints = joint_names(names)
        return [float(x) for x in self.robot.read(joints, "position" if useSensors else "command")]

    def getBodyNames(self, name):
        return list(joint_names(name))

    def simReceived(self):
        """(Simulator only) every motion received, oldest first: [[call, names, angles, times], ...]."""
        return [[r["call"], r["names"], r["keys"], r["times"]] for r in self.robot.received]


class ALRobotPosture:
    """The simulated ALRobotPosture: goToPosture to the model's Crouch or Stand."""

    __qi_threading__ = "multi"  # what @qi.multiThreaded() sets: calls may overlap (reads during a motion)

    NAMES = {"Crouch": "crouch", "Stand": "stand"}

    def __init__(self, robot: SimulatedNao, motion: ALMotion):
        self.robot, self.motion = robot, motion

    def goToPosture(self, postureName, maxSpeedFraction):
        """Go to a posture with a smooth move whose peak speed is ``maxSpeedFraction`` of the joints'
        velocity limit; returns True when reached."""
        if postureName not in self.NAMES:
            raise RuntimeError(f"ALRobotPosture (simulated): unknown posture '{postureName}' "
                               f"(has {', '.join(self.NAMES)})")
        if not 0 < maxSpeedFraction <= 1:
            raise RuntimeError("ALRobotPosture (simulated): maxSpeedFraction must be in (0, 1]")
        goal = nao_posture(self.robot.model, self.NAMES[postureName])
        now = self.robot.read(JOINTS, "command")
        target = np.array([goal[j] for j in JOINTS])
        vmax = float(np.min(self.robot.model.limits.velocity)) * maxSpeedFraction
        # A PCHIP through (0, now), (T/2, midpoint), (T, goal) peaks at about 1.5 x the mean speed.
        duration = max(1.5 * float(np.max(np.abs(target - now))) / vmax, 2 * self.robot.step_s)
        mid = 0.5 * (now + target)
        keys = [np.array([mid[i], target[i]]) for i in range(len(JOINTS))]
        times = [np.array([0.5 * duration, duration])] * len(JOINTS)
        self.robot.start_motion(JOINTS, keys, times, call="goToPosture " + postureName)
        self.motion._wait()
        return True

    def getPosture(self):
        return "Unknown"


class ALMemory:
    """The simulated ALMemory: the joints' Position (sensor, actuator) and ElectricCurrent keys."""

    __qi_threading__ = "multi"  # what @qi.multiThreaded() sets: calls may overlap (reads during a motion)

    def __init__(self, robot: SimulatedNao):
        self.robot = robot

    @staticmethod
    def _parse(key: str) -> tuple[str, str]:
        if key == DCM_TIME_KEY:
            return "", "time"
        if isinstance(key, str) and key.startswith(PREFIX):
            rest = key[len(PREFIX):]
            joint, _, suffix = rest.partition("/")
            if joint in JOINTS and suffix in KEY_SUFFIX:
                return joint, KEY_SUFFIX[suffix]
        raise RuntimeError(f"ALMemory (simulated): no key '{key}'")

    def getData(self, key):
        return self.getListData([key])[0]

    def getListData(self, keys):
        """Values of several keys read at one instant."""
        parsed = [self._parse(k) for k in keys]
        with self.robot.lock:
            self.robot.advance()
            out = []
            cache = {}
            for joint, quantity in parsed:
                if quantity == "time":
                    out.append(1000.0 * (self.robot.sim_time - self.robot.boot_time))
                    continue
                if quantity not in cache:
                    cache[quantity] = dict(zip(JOINTS, self.robot.read(JOINTS, quantity, advance=False)))
                out.append(float(cache[quantity][joint]))
            return out

    def getDataListName(self):
        return [DCM_TIME_KEY] + [almemory_key(j, q) for j in JOINTS for q in ("position", "command", "current")]


def serve(robot: SimulatedNao, listen_url: str):
    """Start a standalone qi session at ``listen_url`` serving ALMotion, ALRobotPosture, ALMemory.
    Returns (session, url actually listened on)."""
    import qi

    session = qi.Session()
    session.listenStandalone(listen_url)
    motion = ALMotion(robot)
    session.registerService("ALMotion", motion)
    session.registerService("ALRobotPosture", ALRobotPosture(robot, motion))
    session.registerService("ALMemory", ALMemory(robot))
    return session, [e for e in session.endpoints() if e.startswith("tcp://")][0]
