"""NAO's ALMemory key scheme: ``Device/SubDeviceList/<joint>/<quantity's path>`` and the DCM time key."""

from __future__ import annotations

#: Where the joints' keys live.
DEVICE_PREFIX = "Device/SubDeviceList/"
#: ALMemory path below ``Device/SubDeviceList/<joint>/`` of each joint quantity: measured angle (rad),
#: motor current (A), commanded angle (rad), stiffness (0 to 1).
QUANTITY_PATH = {
    "position": "Position/Sensor/Value",
    "current": "ElectricCurrent/Sensor/Value",
    "command": "Position/Actuator/Value",
    "stiffness": "Stiffness/Actuator/Value",
}
#: The quantities a sensor log carries and --record samples, in the log's order.
LOGGED_QUANTITIES = ("position", "current", "command")
#: NAO's DCM time (ms since the robot started): the robot-side time of the values read with it.
DCM_TIME_KEY = "DCM/Time"
_QUANTITY_OF_PATH = {path: quantity for quantity, path in QUANTITY_PATH.items()}


def almemory_key(joint: str, quantity: str) -> str:
    """ALMemory key of a joint's quantity, e.g. ``Device/SubDeviceList/LKneePitch/ElectricCurrent/Sensor/Value``."""
    return f"{DEVICE_PREFIX}{joint}/{QUANTITY_PATH[quantity]}"


def parse_almemory_key(key) -> tuple[str, str] | None:
    """(joint, quantity) of a joint quantity's ALMemory key; None for any other key."""
    if not isinstance(key, str) or not key.startswith(DEVICE_PREFIX):
        return None
    joint, _, path = key[len(DEVICE_PREFIX):].partition("/")
    quantity = _QUANTITY_OF_PATH.get(path)
    return None if quantity is None else (joint, quantity)
