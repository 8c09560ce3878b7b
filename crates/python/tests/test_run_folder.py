"""Run folders: `talus.run` as `talus run`, `read_run` of the command line's folders."""

import numpy as np
import pytest

import talus
from conftest import SMALL_PILE, shortened


def test_read_run_reads_a_command_line_run(small_pile_run):
    run = small_pile_run
    np.testing.assert_allclose(run.series["time_s"], [0.0, 0.05, 0.1, 0.15, 0.2, 0.25])
    assert {"kinetic_energy_j", "contacts", "height_m", "angle_left_fit_deg"} <= set(run.series)
    assert run.summary["status"] == "completed" and run.summary["grains"] == 120
    assert run.scenario.dim == 2 and run.scenario.get("seed") == 7
    snapshots = run.snapshots
    assert len(snapshots) == 2 and len(snapshots.paths) == 2
    first, last = snapshots[0], snapshots[-1]
    assert first["time"] == 0.0 and last["time"] == 0.25 and last["step"] == 1250
    assert last["position"].shape == (120, 2)
    assert last["contacts"]["normal"].shape == (len(last["contacts"]["i"]), 2)
    assert np.isnan(last["contacts"]["tangential_force"]).all()
    assert last["bridges"].shape == (0, 2)
    assert [s["time"] for s in snapshots] == [0.0, 0.25]
    with pytest.raises(IndexError):
        snapshots[2]


def test_run_writes_a_run_folder_and_refuses_to_overwrite_one(tmp_path):
    path = shortened(tmp_path, 0.02)
    run = talus.run(path, tmp_path / "out", threads=1, render=False)
    assert run.summary["status"] == "completed"
    assert (tmp_path / "out" / "series.csv").is_file()
    with pytest.raises(talus.RunError, match="holds an earlier run"):
        talus.run(path, tmp_path / "out", render=False)
    again = talus.run(path, tmp_path / "out", render=False, force=True)
    assert again.summary["final"]["state_hash"] == run.summary["final"]["state_hash"]


def test_a_bad_scenario_writes_nothing(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SMALL_PILE.read_text().replace("count = 120", "count = 0"))
    with pytest.raises(talus.ScenarioError, match=r"bad.toml: grains\[0\]"):
        talus.run(bad, tmp_path / "out", render=False)
    assert not (tmp_path / "out").exists()
    with pytest.raises(talus.RunError, match="not a run folder"):
        talus.read_run(tmp_path)
