"""Scenarios: reading, keys set as `talus sweep --set` sets them, errors as the CLI's."""

import pytest

import talus
from conftest import SMALL_PILE, TINY_3D

MINIMAL = """dim = 2
duration = 0.01
dt = 1e-3
output_interval = 5e-3
default_friction = 0.4

[[material]]
name = "sand"
density = 2650.0

[[grains]]
material = "sand"
fill = { kind = "random", min = [-0.001, 0.0], max = [0.001, 0.002], count = 5, radius = [1e-4, 1e-4] }
"""


def test_a_file_loads_with_its_dimension_and_keys():
    scenario = talus.Scenario.load(SMALL_PILE)
    assert scenario.dim == 2
    assert str(scenario.path) == str(SMALL_PILE)
    assert scenario.get("mu") == 0.4
    assert scenario.get("grains.0.fill.count") == 120
    assert scenario.get("wall.1.lift.velocity") == [0.0, 0.05]
    assert scenario.to_toml() == SMALL_PILE.read_text()
    assert talus.Scenario.from_toml(TINY_3D).dim == 3
    with pytest.raises(KeyError):
        scenario.get("solver.displacement_tol")


def test_set_changes_keys_as_sweep_set_does():
    scenario = talus.Scenario.load(SMALL_PILE)
    copy = scenario.copy()
    scenario.set("mu", 0.6)
    scenario.set("solver.displacement_tol", 1e-8)  # optional: added
    scenario.set("duration", 1)  # an integer for a float
    scenario.set("wall.1.lift.start", 0.02)
    assert scenario.get("default_friction") == 0.6
    assert scenario.get("solver.displacement_tol") == 1e-8
    assert scenario.get("duration") == 1.0 and isinstance(scenario.get("duration"), float)
    assert scenario.get("wall.1.lift.start") == 0.02
    assert copy.get("mu") == 0.4, "a copy is not changed"
    again = talus.Scenario.from_toml(scenario.to_toml())
    assert again.get("mu") == 0.6 and again.get("solver.displacement_tol") == 1e-8


def test_a_bad_key_or_value_of_set_raises_and_changes_nothing():
    scenario = talus.Scenario.load(SMALL_PILE)
    text = scenario.to_toml()
    with pytest.raises(talus.ScenarioError, match="`solver.no_such_key` is not a key"):
        scenario.set("solver.no_such_key", 1.0)
    with pytest.raises(talus.ScenarioError, match="dt"):
        scenario.set("dt", "soon")
    with pytest.raises(talus.ScenarioError, match="no entry `7`"):
        scenario.set("wall.7.lift.start", 0.0)
    with pytest.raises(TypeError):
        scenario.set("mu", object())
    assert scenario.to_toml() == text


def test_errors_name_the_file_the_key_and_its_line():
    bad = MINIMAL.replace("count = 5", "count = 5.5")
    with pytest.raises(talus.ScenarioError) as error:
        talus.Scenario.from_toml(bad, "pile.toml")
    message = str(error.value)
    assert message.startswith("pile.toml: grains[0].fill.count (line 13): "), message
    assert isinstance(error.value, ValueError)
    typo = MINIMAL.replace("duration", "duraton")
    with pytest.raises(talus.ScenarioError, match=r"duraton \(line 2\).*did you mean `duration`"):
        talus.Scenario.from_toml(typo, "pile.toml")
    with pytest.raises(talus.ScenarioError, match="dim"):
        talus.Scenario.from_toml(MINIMAL.replace("dim = 2", ""))
    with pytest.raises(FileNotFoundError):
        talus.Scenario.load("no/such/scenario.toml")


def test_values_the_build_refuses_raise_when_the_simulation_is_built():
    scenario = talus.Scenario.from_toml(MINIMAL.replace("radius = [1e-4, 1e-4]", "radius = [0.0, 1e-4]"), "pile.toml")
    with pytest.raises(talus.ScenarioError, match=r"pile.toml: grains\[0\]"):
        talus.Simulation(scenario)
    scenario = talus.Scenario.from_toml(MINIMAL)
    with pytest.raises(talus.ScenarioError, match="dt"):
        scenario.set("dt", -1.0)
        talus.Simulation(scenario)


def test_unusual_values_warn_with_the_file():
    with pytest.warns(UserWarning, match="pile.toml: wall: no walls"):
        talus.Simulation(talus.Scenario.from_toml(MINIMAL, "pile.toml"))


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_no_input_panics():
    # the file cut short at every tenth character, and a few broken values: each is refused
    # with a ScenarioError or builds, never a PanicException
    texts = [MINIMAL[:k] for k in range(0, len(MINIMAL), 10)]
    texts += [
        MINIMAL.replace("count = 5", "count = 1e300"),
        MINIMAL.replace("count = 5", "count = -1"),
        MINIMAL.replace("dt = 1e-3", "dt = nan"),
        MINIMAL.replace("dt = 1e-3", "dt = 1e-300"),
        MINIMAL.replace("[[grains]]", "[[grains]]\n[[grains]]"),
        MINIMAL.replace("dim = 2", "dim = 7"),
        MINIMAL.replace("dim = 2", "dim = 3"),
        "\x00\xff",
    ]
    for text in texts:
        try:
            sim = talus.Simulation(talus.Scenario.from_toml(text))
            sim.step(2)
        except talus.ScenarioError:
            pass
