"""One contact simulation end to end: run the route in MuJoCo, judge it, measure the agreement with our model."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from standup.config.sections import Config
from standup.contact.agreement import agreement
from standup.contact.run import SimulationRecord, simulate_route
from standup.contact.verdict import Verdict, judge
from standup.evaluate.energy import Evaluation
from standup.model.route import Route


@dataclass
class SimulationResult:
    """The record of the run, its verdict, the agreement block of summary.json, ``standup
    evaluate``'s Evaluation of the route, and our ZMP (m) of the simulated motion at each sample."""

    record: SimulationRecord
    verdict: Verdict
    agreement: dict
    evaluation: Evaluation
    zmp_simulated: np.ndarray


def simulate(model, route: Route, config: Config, evaluation: Evaluation | None = None) -> SimulationResult:
    """Simulate ``route`` on ``model`` (a SagittalModel) with ``config``'s [simulate] section."""
    record = simulate_route(model, route, config)
    verdict = judge(record, model, config)
    block, ev, zmp_sim = agreement(model, record, route, config, evaluation)
    return SimulationResult(record, verdict, block, ev, zmp_sim)
