"""Shared fixtures: the small scenarios of the tests and a `talus run` of the small pile."""

import os
import pathlib
import subprocess

import pytest

import talus

ROOT = pathlib.Path(__file__).resolve().parents[3]
# 120 discs in a box lifted at 5 cm/s: 1 250 steps, about two seconds
SMALL_PILE = ROOT / "crates" / "cli" / "tests" / "fixtures" / "small-pile.toml"

# 40 spheres dropped into a cylinder, settled, the cylinder lifted: 3D, with a settling
TINY_3D = """
dim = 3
seed = 3
duration = 0.01
dt = 2e-4
output_interval = 0.005
gravity = [0.0, 0.0, -9.81]
default_friction = 0.4

[settle]
speed = 5e-3
max_time = 0.5

[[material]]
name = "sand"
density = 2650.0

[[wall]]
material = "sand"
shape = { kind = "box", center = [0.0, 0.0, -0.002], half_extents = [0.01, 0.01, 0.002] }

[[wall]]
material = "sand"
name = "enclosure"
shape = { kind = "cylinder", center = [0.0, 0.0, 0.004], radius = 0.0015, height = 0.008 }
lift = { velocity = [0.0, 0.0, 0.05], start = 0.0 }

[[grains]]
material = "sand"
fill = { kind = "deposit", within = "enclosure", count = 40, radius = [0.0002, 0.0003] }
"""


def shortened(tmp_path, duration, name="short.toml"):
    """The small pile cut to `duration` seconds, written as a file of its own."""
    scenario = talus.Scenario.load(SMALL_PILE)
    scenario.set("duration", duration)
    path = tmp_path / name
    path.write_text(scenario.to_toml())
    return path


def cli_run(scenario, out):
    """`talus run --no-render SCENARIO --out OUT`: the `talus` binary of $TALUS_BIN (which
    `scripts/test` points at the build it tested), else the command line's library through
    `talus.run`."""
    binary = os.environ.get("TALUS_BIN")
    if binary:
        subprocess.run(
            [binary, "run", "--no-render", str(scenario), "--out", str(out)],
            check=True,
            capture_output=True,
        )
        return talus.read_run(out)
    return talus.run(scenario, out, render=False)


@pytest.fixture(scope="session")
def small_pile_run(tmp_path_factory):
    """The small pile run by the command line into a run folder."""
    return cli_run(SMALL_PILE, tmp_path_factory.mktemp("cli") / "small-pile")


@pytest.fixture(scope="session")
def finished(small_pile_run):
    """The small pile simulated from Python to its end, with `measure()` at every output
    interval."""
    sim = talus.Simulation(talus.Scenario.load(SMALL_PILE))
    rows = [sim.measure()]
    for k in range(1, 6):
        sim.run(until=0.05 * k, progress=False)
        rows.append(sim.measure())
    return sim, rows
