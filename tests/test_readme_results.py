"""The optimum's numbers on docs/results/optimum.md come from docs/optimal_nao/results.json, and that file
is what a fresh solve gives."""

import importlib.util
import json

import pytest
from conftest import REPO

RESULTS = REPO / "docs" / "optimal_nao" / "results.json"


def make_results():
    spec = importlib.util.spec_from_file_location("make_results", REPO / "docs" / "optimal_nao" / "make_results.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_optimum_page_tables_are_generated_from_the_results_file():
    tables = make_results().markdown_tables(json.loads(RESULTS.read_text()))
    assert tables in (REPO / "docs" / "results" / "optimum.md").read_text()


@pytest.mark.slow
def test_results_file_is_what_a_fresh_solve_gives():
    from standup.config.load import load_config
    from standup.evaluate.energy import evaluate_motion, motion_from_route
    from standup.model.sagittal import SagittalModel
    from standup.optimal.solve import optimal_route

    results = json.loads(RESULTS.read_text())["routes"]["optimal_lost_energy"]
    model, config = SagittalModel(), load_config()
    fresh = optimal_route(model, config)
    assert fresh.lost_energy.sum() == pytest.approx(results["solver"]["lost_energy_total"], rel=1e-6)
    m = evaluate_motion(model, motion_from_route(fresh.route, config), config).metrics["total"]
    assert m["lost_energy"] == pytest.approx(results["evaluate"]["lost_energy"]["total"], rel=1e-6)
    assert m["electrical_power_w"] == pytest.approx(results["evaluate"]["electrical_power_w"], rel=1e-6)


def test_the_page_prose_on_the_optimum_of_the_route_read_as_the_motion_holds_for_the_results_file():
    """docs/results/optimum.md: the optimum of the route read as the motion has a lower own cost than the
    feasible optimum, but costs more once executed."""
    routes = json.loads(RESULTS.read_text())["routes"]
    as_motion, feasible = routes["optimal_lost_energy_of_the_route_as_motion"], routes["optimal_lost_energy"]
    assert as_motion["solver"]["lost_energy_total"] < feasible["solver"]["lost_energy_total"]
    assert as_motion["evaluate"]["lost_energy"]["total"] > feasible["evaluate"]["lost_energy"]["total"]
    text = " ".join((REPO / "docs" / "results" / "optimum.md").read_text().split())
    assert "its own cost (second table) is lower than the feasible optimum's" in text
    assert "executed it costs more than the feasible optimum" in text
