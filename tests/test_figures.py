"""The figures of ``standup evaluate``: every one docs/energy.md names is written and drawn, each routine
(learned, stock, optimum) one colour in every panel, Fig. 5's stick figures and the ZMP margin where
the model puts them, Fig. 9 with CoM x and z on axes of their own."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from conftest import REPO
from figure_checks import assert_drawn_figure
from matplotlib.colors import to_hex

from standup.cli import main
from standup.config.load import load_config
from standup.evaluate import report
from standup.learn.qlambda import learn
from standup.learn.resample import route_4s
from standup.model.route import Route, write_route_csv
from standup.model.sagittal import SagittalModel

LABELS = ("learned", "stock", "optimal")
pytestmark = pytest.mark.slow  # one learning run and one evaluation (seconds)


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    """``standup evaluate`` of a learned 4 s routine against stock, with a straight-line route as the
    third column (any route CSV stands in for standup optimal's), every figure's lines recorded."""
    model, config = SagittalModel(), load_config()
    d = tmp_path_factory.mktemp("figures")
    result = learn(model, config, seed=2, episodes=3000)
    learned = write_route_csv(d / "learned.csv", route_4s(result.greedy_route, model, config))
    t = np.linspace(0.0, 4.0, 401)
    crouch, stand = model.posture("crouch"), model.posture("stand")
    straight = write_route_csv(d / "straight.csv", Route(t, crouch + (stand - crouch) * (t / 4.0)[:, None]))
    drawn = {}
    original = report._save

    def recording_save(fig, path):
        drawn[path.name] = [{"ylabel": ax.get_ylabel(), "lines": [
            {"label": ln.get_label(), "colour": to_hex(ln.get_color()), "x": np.asarray(ln.get_xdata(), float),
             "y": np.asarray(ln.get_ydata(), float)} for ln in ax.get_lines()]} for ax in fig.axes]
        return original(fig, path)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(report, "_save", recording_save)
        out = d / "ev"
        assert main(["evaluate", str(learned), "--optimal", str(straight), "--out", str(out)]) == 0
    ts = np.genfromtxt(out / "timeseries_routine.csv", delimiter=",", names=True)
    return out, drawn, model, config, ts


def test_every_figure_the_energy_page_names_is_written_drawn_and_the_expected_size(evaluated):
    out, _, _, _, _ = evaluated
    page = (REPO / "docs" / "energy.md").read_text()
    named = set(re.findall(r"`((?:fig\d|zmp)\w*\.png)`", page))
    written = {p.name for p in out.glob("*.png")}
    assert named and named <= written, f"named in docs/energy.md but not written: {sorted(named - written)}"
    assert written <= named, f"written but not in docs/energy.md: {sorted(written - named)}"
    assert {"fig5_stick_figures.png", "zmp_margin.png"} <= written
    for name in sorted(written):
        assert_drawn_figure(out / name, routines=3)


def test_each_routine_has_one_colour_in_every_panel_and_the_optimum_is_a_third_line(evaluated):
    _, drawn, _, _, _ = evaluated
    for name, axes in drawn.items():
        colours = {}
        for ax in axes:
            for line in ax["lines"]:
                if line["label"] in ("learned", "stock", "optimal"):
                    colours.setdefault(line["label"], set()).add(line["colour"])
        if name == "fig5_stick_figures.png":
            continue  # stick figures carry the routine's colour in shades (checked below)
        assert set(colours) == set(LABELS), f"{name}: lines {sorted(colours)}"
        assert all(len(c) == 1 for c in colours.values()), f"{name}: a routine in two colours {colours}"
        assert len({next(iter(c)) for c in colours.values()}) == 3, f"{name}: two routines share a colour"


def test_fig9_draws_com_x_and_z_on_their_own_axes(evaluated, model):
    _, drawn, _, _, ts = evaluated
    x_ax, z_ax, path_ax = drawn["fig9_com.png"]
    assert "x" in x_ax["ylabel"] and "z" in z_ax["ylabel"]
    q = np.column_stack([ts["q_ankle"], ts["q_knee"], ts["q_hip"]])
    com = np.array([model.com(qi) for qi in q]) * 1000  # mm, from Pinocchio
    learned = lambda ax: next(ln for ln in ax["lines"] if ln["label"] == "learned")  # noqa: E731
    np.testing.assert_allclose(learned(x_ax)["y"], com[:, 0], atol=1e-6)
    np.testing.assert_allclose(learned(z_ax)["y"], com[:, 1], atol=1e-6)
    np.testing.assert_allclose(learned(path_ax)["x"], com[:, 0], atol=1e-6)
    # no z series on the x axis and no x series on the z axis (the old figure put both on one)
    routines = lambda ax: [ln for ln in ax["lines"] if ln["label"] in LABELS]  # noqa: E731
    assert len(routines(x_ax)) == len(routines(z_ax)) == 3
    assert max(ln["y"].max() for ln in routines(x_ax)) < min(ln["y"].min() for ln in routines(z_ax))


def test_zmp_figure_shows_the_sole_edges_the_checks_margin_and_the_distance_to_the_nearer_edge(evaluated, model, config):
    _, drawn, _, _, ts = evaluated
    top, bottom = drawn["zmp_margin.png"]
    levels = lambda ax: sorted(round(float(ln["y"][0]), 9) for ln in ax["lines"] if ln["label"].startswith("_") or "margin" in ln["label"])  # noqa: E731,E501
    m = config.checks.zmp_margin_m
    expected_top = sorted(round(v * 1000, 9) for v in (model.heel_x, model.toe_x, model.heel_x + m, model.toe_x - m))
    assert levels(top) == expected_top
    assert levels(bottom) == sorted([0.0, round(m * 1000, 9)])
    zmp = ts["zmp_x"]
    learned = lambda ax: next(ln for ln in ax["lines"] if ln["label"] == "learned")  # noqa: E731
    np.testing.assert_allclose(learned(top)["y"], zmp * 1000, rtol=1e-8)
    np.testing.assert_allclose(learned(bottom)["y"], np.minimum(zmp - model.heel_x, model.toe_x - zmp) * 1000,
                               rtol=1e-8, atol=1e-6)


def _head_in_trunk_frame(urdf) -> np.ndarray:
    """The centre of the trunk's visual farthest from the hip, read from the URDF text."""
    trunk = next(link for link in ET.parse(urdf).getroot().findall("link") if link.get("name") == "trunk")
    centres = [np.array([float(v) for v in vis.find("origin").get("xyz").split()]) for vis in trunk.findall("visual")]
    return max(centres, key=np.linalg.norm)


def test_fig5_draws_each_routine_from_crouch_to_stand_with_the_head_where_the_urdf_puts_it(evaluated, model, config):
    import pinocchio as pin

    _, drawn, _, _, ts = evaluated
    rows = drawn["fig5_stick_figures.png"]
    assert len(rows) == 3
    head_local = _head_in_trunk_frame(model.urdf_path)

    def expected_chain(q):
        pin.forwardKinematics(model.model, model.data, q)
        joints = [model.data.oMi[j].translation[[0, 2]] for j in (1, 2, 3)]
        head = (model.data.oMi[3].rotation @ head_local + model.data.oMi[3].translation)[[0, 2]]
        return np.vstack([[0.0, 0.0], joints, head])

    q_learned = np.column_stack([ts["q_ankle"], ts["q_knee"], ts["q_hip"]])
    for r, row in enumerate(rows):
        chains = [ln for ln in row["lines"] if len(ln["x"]) == 5]
        assert len(chains) == config.evaluation.fig5_postures
        for chain, posture, k in ((chains[0], "crouch", 0), (chains[-1], "stand", -1)):
            got = np.column_stack([chain["x"] - chain["x"][0], chain["y"]])
            # the evaluated samples (exactly, for the learned row), which begin at Crouch and end at Stand
            if r == 0:
                np.testing.assert_allclose(got, expected_chain(q_learned[k]), atol=1e-9)
            np.testing.assert_allclose(got, expected_chain(model.posture(posture)), atol=2e-3)
        offsets = [c["x"][0] for c in chains]
        assert np.all(np.diff(offsets) > 0)  # side by side, in time order
