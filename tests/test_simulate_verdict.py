"""The verdict of a contact simulation from its record, on hand-made records with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from standup.config.load import load_config
from standup.contact.run import SimulationRecord
from standup.contact.verdict import judge
from standup.model.sagittal import SagittalModel


@pytest.fixture(scope="module")
def nao():
    return SagittalModel()


def _record(model, n=200, heel=None, toe=None, x=None, pitch=None, end="stand", com_ratio=1.0, stopped=False):
    t = np.arange(n) * 0.01
    q = np.tile(model.posture(end), (n, 1))
    base = np.zeros((n, 3))
    base[:, 0] = 0.0 if x is None else x
    base[:, 2] = 0.0 if pitch is None else pitch
    com_z = np.full(n, model.com(model.posture("stand"))[1])
    zeros = np.zeros(n)
    return SimulationRecord(
        t=t, base=base, q=q, qd=np.zeros((n, 3)), qdd=np.zeros((n, 3)), tau=np.zeros((n, 3)), command=q, q_ref=q,
        limit=np.ones((n, 3)), normal_force=np.ones(n), cop_x=zeros, heel_z=zeros if heel is None else heel,
        toe_z=zeros if toe is None else toe, com=np.column_stack([zeros, com_ratio * com_z]), com_cmd_z=com_z,
        route_duration_s=float(t[-1]), stopped_early=stopped, envelope_note="", gains={}, rotor_inertia=np.zeros(3))


def _bump(n, height, at=50, width=20):
    y = np.zeros(n)
    y[at:at + width] = height
    return y


def test_a_still_record_at_stand_stood(nao):
    assert judge(_record(nao), nao, load_config()).name == "stood"


def test_a_heel_that_lifts_past_the_threshold_and_lands_again_tipped(nao):
    cfg = load_config()
    lift = cfg.simulate.lift_threshold_m
    assert judge(_record(nao, heel=_bump(200, 1.5 * lift)), nao, cfg).name == "tipped"
    assert judge(_record(nao, toe=_bump(200, 0.5 * lift)), nao, cfg).name == "stood"


def test_a_flat_foot_that_slides_past_the_threshold_slipped_and_a_tip_takes_precedence(nao):
    cfg = load_config()
    slide = np.linspace(0.0, 2 * cfg.simulate.slip_threshold_m, 200)
    assert judge(_record(nao, x=slide), nao, cfg).name == "slipped"
    both = judge(_record(nao, x=slide, toe=_bump(200, 2 * cfg.simulate.lift_threshold_m)), nao, cfg)
    assert both.name == "tipped" and len(both.reasons) == 2


def test_a_pitched_over_foot_or_a_sunken_com_fell(nao):
    cfg = load_config()
    pitch = np.linspace(0.0, 1.2 * cfg.simulate.fall_pitch_rad, 200)
    assert judge(_record(nao, pitch=pitch, stopped=True), nao, cfg).name == "fell"
    sunk = 0.9 * cfg.simulate.fall_com_height_fraction
    assert judge(_record(nao, com_ratio=sunk), nao, cfg).name == "fell"


def test_ending_away_from_stand_is_short(nao):
    v = judge(_record(nao, end="crouch"), nao, load_config())
    assert v.name == "short" and "short of Stand" in v.reasons[0]
