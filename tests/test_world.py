"""The World contract: both worlds implement it with the same signatures, and count
deliveries from typed skill events the same way."""

from __future__ import annotations

import inspect

import pytest

from pgswarm.core.skills import Skills
from pgswarm.flat import FlatWorld
from pgswarm.scenario import load_scenario
from pgswarm.world import World

MEMBERS = [
    name
    for name, value in vars(World).items()
    if not name.startswith("_") and (callable(value) or isinstance(value, property))
]


def _signature(cls: type, name: str) -> inspect.Signature | str:
    """A method's signature; 'value' for a property or an attribute set in __init__."""
    member = inspect.getattr_static(cls, name, None)
    if member is None or isinstance(member, property):
        return "value"
    sig = inspect.signature(member)
    return sig.replace(return_annotation=inspect.Signature.empty)


def test_the_contract_names_what_the_runner_needs() -> None:
    for name in ("dt", "fidelity", "robot_ids", "add_robot", "remove_robot", "robot", "step"):
        assert name in MEMBERS
    assert {"positions", "agents_near", "area_counts", "remove_from_areas"} <= set(MEMBERS)


@pytest.mark.parametrize("member", MEMBERS)
def test_flat_and_twin_match_the_contract_signatures(member: str) -> None:
    from pgswarm.sim.twin_world import TwinWorld

    want = _signature(World, member)
    assert _signature(FlatWorld, member) == want
    assert _signature(TwinWorld, member) == want


def test_flat_world_is_a_world_and_counts_deliveries_from_skill_events() -> None:
    layout = load_scenario("brick_layering").layout("physical")
    world = FlatWorld(layout, seed=0, robots=2)
    assert isinstance(world, World)
    assert world.robot_ids == ["a0", "a1"] and world.can_add_robots
    assert world.add_robot() == "a2"
    world.remove_robot("a1")
    assert world.robot_ids == ["a0", "a2"]
    assert world.add_robot() == "a3"  # ids are never reused
    robot: Skills = world.robot("a0")
    slots = robot.slots("area1")
    world.set_pose("a0", float(slots[0, 0]), float(slots[0, 1]) - 0.2)
    x, y, _ = robot.pose()
    handle = next(i for i, (c, *_rest) in enumerate(world.bricks()) if c == "red")
    world.set_brick(handle, x, y + 0.1)
    world.step()
    while (status := robot.pick(handle)).name == "RUNNING":
        world.step()
    assert status.name == "SUCCESS"
    while (status := robot.place("area1", 0)).name == "RUNNING":
        world.step()
    assert status.name == "SUCCESS"
    kinds = [(e.kind, e.colour, e.area, e.slot, e.brick) for e in robot.events]
    assert kinds == [("picked", "red", None, None, handle), ("placed", "red", "area1", 0, handle)]
    assert [(d.agent, d.colour, d.area) for d in world.deliveries] == [("a0", "red", "area1")]


def test_twin_world_is_a_world_that_adds_only_its_spare_robots() -> None:
    from pgswarm.sim.twin_world import TwinWorld, TwinWorldError

    layout = load_scenario("brick_layering").layout("physical")
    world = TwinWorld(layout, robots=2, bricks={}, seed=0)
    assert isinstance(world, World)
    assert world.robot_ids == ["r0", "r1"] and not world.can_add_robots  # built without spares
    assert world.fidelity.startswith("twin (perception ")
    with pytest.raises(TwinWorldError, match="no spare robot left to join"):
        world.add_robot()
    spare = TwinWorld(layout, robots=2, bricks={}, seed=0, spares=1)
    assert spare.robot_ids == ["r0", "r1"] and spare.can_add_robots
    assert spare.add_robot() == "r2" and spare.robot_ids == ["r0", "r1", "r2"]
    assert not spare.can_add_robots
