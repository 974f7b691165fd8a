"""A robot sensor log as a measured motion for evaluation: legs merged, HipPitch -> planar hip, currents summed."""

from __future__ import annotations

from standup.config.sections import Config
from standup.evaluate.energy import Motion, motion_from_measured
from standup.nao.sensor_log import SensorLog, planar_route, read_sensor_log


def motion_from_log(model, log: SensorLog, config: Config, label: str = "log") -> Motion:
    """The measured motion of a sensor log (legs averaged, HipPitch -> planar hip) on the evaluation
    grid, with its summed currents (``standup.evaluate.energy.motion_from_measured``)."""
    return motion_from_measured(planar_route(model, log), log.current(), log.source, config, label)


def read_log_motion(path, model, config: Config, label: str = "log") -> Motion:
    """The measured motion of the sensor log CSV at ``path``, read within ``[limits]``."""
    return motion_from_log(model, read_sensor_log(path, config.limits), config, label)
