"""`cellctl.cad.plan` takes a STEP cell when the wheel has the `step` feature (OpenCASCADE):
the example cell as STEP (written by OpenCASCADE's writer through OCP) plans to the glTF cell's
job within 0.01 mm; without the feature the file is refused saying how to enable it."""

import os
import pathlib

import numpy as np
import pytest

import cellctl
import cellctl.cad as cad

CELL = pathlib.Path(__file__).resolve().parents[2] / "examples" / "cell"


def test_ci_builds_the_wheel_with_step():
    # CI installs OpenCASCADE and builds the wheel with the feature: the tests below must not skip.
    if os.environ.get("CI") == "true":
        assert cad.STEP


@pytest.mark.skipif(not cad.STEP, reason="the wheel was built without the `step` feature")
def test_the_step_cell_plans_to_the_gltf_cells_job():
    g = cad.plan(CELL / "cell.gltf")
    s = cad.plan(CELL / "cell.step")
    assert [(p["name"], p["target"]) for p in g.parts] == [(p["name"], p["target"]) for p in s.parts]
    for a, b in zip(g.parts, s.parts):
        assert np.allclose(a["pick"], b["pick"], atol=0.01)
        assert np.allclose(a["place"], b["place"], atol=0.01)
    assert np.allclose(g.moves, s.moves, atol=0.01)
    assert g.to_jbi() == s.to_jbi()


@pytest.mark.skipif(cad.STEP, reason="the wheel reads STEP")
def test_without_the_feature_a_step_cell_says_how_to_enable_it():
    with pytest.raises(cellctl.PlanError, match="--features step"):
        cad.plan(CELL / "cell.step")
