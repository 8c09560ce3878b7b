"""Simulations: the same physics as `talus run`, arrays, set_grains, checkpoints, the GIL,
Ctrl-C, frames."""

import contextlib
import math
import os
import signal
import threading
import time

import numpy as np
import pytest

import talus
from conftest import SMALL_PILE, TINY_3D, shortened


def test_a_run_ends_bit_identical_to_the_command_line(finished, small_pile_run):
    sim, _ = finished
    expected = small_pile_run.summary["final"]["state_hash"]
    assert sim.state_hash == expected
    assert sim.summary()["final"]["state_hash"] == expected
    assert sim.summary()["status"] == "completed"
    assert math.isclose(sim.time, 0.25)
    last = small_pile_run.snapshots[-1]
    grains = sim.grains()
    assert np.array_equal(grains["position"], last["position"])
    assert np.array_equal(grains["velocity"], last["velocity"])


def test_measure_gives_the_rows_of_series_csv(finished, small_pile_run):
    _, rows = finished
    series = small_pile_run.series
    assert len(series["time_s"]) == len(rows) == 6
    for k, row in enumerate(rows):
        for name, value in row.items():
            expected = series[name][k]
            same = value == expected or (math.isnan(value) and math.isnan(expected))
            assert same, f"row {k}, {name}: {value} != {expected}"


def test_arrays_have_their_shapes_and_units(finished):
    sim, _ = finished
    g = sim.grains()
    n = sim.grain_count
    assert n == 120
    assert g["position"].shape == g["velocity"].shape == g["origin"].shape == (n, 2)
    assert g["angular_velocity"].shape == g["radius"].shape == g["mass"].shape == (n,)
    assert g["wet"].dtype == bool and g["fixed"].dtype == bool and not g["wet"].any()
    assert list(g["id"]) == sorted(set(g["id"]))
    assert (g["radius"] >= 1.5e-4).all() and (g["radius"] <= 3e-4).all()  # m
    # spheres of quartz: kg
    np.testing.assert_allclose(g["mass"], 2650 * 4 / 3 * np.pi * g["radius"] ** 3, rtol=1e-12)
    assert (g["position"][:, 1] > 0).all(), "above the floor (m)"
    c = sim.contacts()
    m = len(c["i"])
    assert m > n / 2
    assert c["point"].shape == c["normal"].shape == c["tangential_force"].shape == (m, 2)
    np.testing.assert_allclose(np.linalg.norm(c["normal"], axis=1), 1.0, rtol=1e-12)
    assert (c["normal_force"] > 0).all()
    # Coulomb: the friction within mu times the normal force
    friction = np.linalg.norm(c["tangential_force"], axis=1)
    assert (friction <= 0.4 * c["normal_force"] * (1 + 1e-9) + 1e-15).all()
    # the pile's weight is carried by the floor (N)
    weight = g["mass"].sum() * 9.81
    floor = c["normal_force"][c["wall"]].sum()
    assert 0.9 * weight < floor < 1.1 * weight
    stats = sim.stats
    assert stats["active_contacts"] == m and stats["contacts"] >= m and stats["sweeps"] > 0
    w = sim.walls()
    assert w["position"].shape == (len(w["id"]), 2) and len(w["outline"]) == len(w["id"])
    assert len(sim.bridges()["i"]) == 0


def test_set_grains_drives_grains_between_steps(tmp_path):
    sim = talus.Simulation(shortened(tmp_path, 0.02))
    sim.step(10)
    g = sim.grains()
    top = int(np.argmax(g["position"][:, 1]))
    top_id = g["id"][top]
    # the top grain pulled up: fixed, at 1 cm/s, for 20 steps
    sim.set_grains([top_id], velocity=[0.0, 0.01], angular_velocity=0.0, fixed=True)
    sim.step(20)
    after = sim.grains()
    np.testing.assert_allclose(after["position"][top] - g["position"][top], [0.0, 20 * 2e-4 * 0.01], atol=1e-12)
    assert after["fixed"][top] and after["fixed"].sum() == 1
    # a broadcast velocity for all, then let go
    sim.set_grains(after["id"], velocity=np.zeros(2), fixed=False)
    assert not sim.grains()["fixed"].any()
    assert (sim.grains()["velocity"] == 0).all()
    before = sim.grains()
    for bad in [
        dict(ids=[10_000], velocity=[0.0, 0.0]),
        dict(ids=[top_id, top_id], fixed=True),
        dict(ids=[top_id], velocity=[0.0, 0.0, 0.0]),
        dict(ids=[top_id, 0], velocity=np.zeros((3, 2))),
        dict(ids=[top_id], velocity=[0.0, 1e4]),
        dict(ids=[top_id], velocity=[0.0, float("nan")]),
        dict(ids=[top_id], angular_velocity=np.zeros((1, 3))),
        dict(ids=[[1, 2]], fixed=True),
        dict(ids=[1.5], fixed=True),
    ]:
        with pytest.raises(ValueError):
            sim.set_grains(**bad)
    after = sim.grains()
    for key in before:
        assert np.array_equal(before[key], after[key]), key


def test_a_checkpoint_resumes_to_the_same_state(tmp_path):
    scenario = talus.Scenario.load(shortened(tmp_path, 0.1))
    whole = talus.Simulation(scenario)
    whole.run(progress=False)
    part = talus.Simulation(scenario)
    part.run(until=0.04, progress=False)
    part.save_checkpoint(tmp_path / "saved")
    resumed = talus.Simulation.resume(tmp_path / "saved")
    assert resumed.steps == part.steps and resumed.state_hash == part.state_hash
    resumed.run(progress=False)
    assert resumed.state_hash == whole.state_hash
    assert resumed.summary()["final"]["state_hash"] == whole.state_hash
    with pytest.raises(FileNotFoundError):
        talus.Simulation.resume(tmp_path / "nothing")


def test_the_gil_is_released_while_steps_compute(tmp_path):
    sim = talus.Simulation(shortened(tmp_path, 0.1))
    worker = threading.Thread(target=lambda: sim.run(progress=False))
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.005)
    worker.join()
    assert math.isclose(sim.time, 0.1)
    assert ticks > 20, f"the main thread ran {ticks} times while the simulation ran"


@contextlib.contextmanager
def interrupt_after(seconds):
    """SIGINT sent to this process after `seconds`, within the block only: a signal that comes
    after it is ignored, so that it cannot stop another test."""
    armed = True

    def handler(signum, frame):
        if armed:
            raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, handler)
    timer = threading.Timer(seconds, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        yield
    finally:
        armed = False
        timer.cancel()
        timer.join()
        signal.signal(signal.SIGINT, previous)


def test_ctrl_c_stops_at_the_end_of_a_step_with_the_state_intact(finished):
    sim = talus.Simulation(SMALL_PILE)
    with interrupt_after(0.3), pytest.raises(KeyboardInterrupt, match="at the end of a step"):
        sim.run(progress=False)
    stopped_at = sim.steps
    assert 0 < stopped_at < 1250
    again = talus.Simulation(SMALL_PILE)
    again.step(stopped_at)
    assert again.state_hash == sim.state_hash
    sim.run(progress=False)
    assert sim.state_hash == finished[0].state_hash


def test_ctrl_c_stops_the_settling_and_it_goes_on(tmp_path):
    scenario = talus.Scenario.from_toml(TINY_3D, "tiny.toml")
    # 100 spheres settling to 1 mm/s: about a second
    scenario.set("grains.0.fill.count", 100)
    scenario.set("wall.1.shape.radius", 0.0024)
    scenario.set("settle.speed", 1e-3)
    whole = talus.Simulation(scenario)
    settled = whole.settle(progress=False)
    assert settled["steps"] > 0 and whole.time == 0.0 and not whole.settling
    sim = talus.Simulation(scenario)
    assert sim.settling
    with interrupt_after(0.2), pytest.raises(KeyboardInterrupt):
        sim.settle(progress=False)
    assert sim.settling
    assert sim.settle(progress=False)["steps"] == settled["steps"]
    assert sim.state_hash == whole.state_hash


def test_ctrl_c_stops_a_run_into_its_folder(tmp_path):
    with interrupt_after(0.3), pytest.raises(KeyboardInterrupt, match="talus run --resume"):
        talus.run(SMALL_PILE, tmp_path / "stopped", render=False)
    run = talus.read_run(tmp_path / "stopped")
    assert run.summary["status"] == "interrupted"
    assert (tmp_path / "stopped" / "checkpoint.bin").is_file()
    # the process's later runs are not stopped by the signal that is gone
    assert talus.run(shortened(tmp_path, 0.01), tmp_path / "later", render=False).summary["status"] == "completed"


def test_3d_settles_and_runs_with_3d_arrays():
    sim = talus.Simulation(talus.Scenario.from_toml(TINY_3D, "tiny.toml"))
    assert sim.dim == 3
    sim.run(progress=False)
    assert math.isclose(sim.time, 0.01)
    g = sim.grains()
    assert g["position"].shape == g["angular_velocity"].shape == (40, 3)
    c = sim.contacts()
    assert c["normal"].shape[1] == 3 and c["tangential_force"].shape[1] == 3
    summary = sim.summary()
    assert summary["dim"] == 3 and summary["settle"]["steps"] > 0
    assert set(sim.measure()) >= {"time_s", "kinetic_energy_j", "height_m", "packing_fraction"}


def test_a_frame_is_an_rgba_array_of_its_size(tmp_path):
    sim = talus.Simulation(shortened(tmp_path, 0.01))
    sim.run(progress=False)
    image = sim.frame(width=320, height=200)
    assert image.shape == (200, 320, 4) and image.dtype == np.uint8
    assert (image[..., 3] == 255).all()
    assert (image[..., :3] < 200).any(), "grains drawn on the white background"
    assert sim.frame(64, 48, colour="speed").shape == (48, 64, 4)
    with pytest.raises(ValueError, match="colour"):
        sim.frame(colour="plaid")
    with pytest.raises(ValueError, match="pixels"):
        sim.frame(width=4)
    sim.save_frame(tmp_path / "frame.png", width=160, height=100, colour="force")
    assert (tmp_path / "frame.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    tiny = talus.Simulation(talus.Scenario.from_toml(TINY_3D))
    assert tiny.frame(96, 64, view="side").shape == (64, 96, 4)
