"""Skill events and the one delivery rule every world uses."""

from __future__ import annotations

from pgswarm.core.events import DELIVERY_KINDS, SKILL_EVENT_KINDS, Delivery, SkillEvent, delivery_of


def test_placed_and_put_down_deliver_and_nothing_else_does() -> None:
    placed = SkillEvent(1.5, "placed", "red", "area1", 3, 7)
    assert delivery_of(placed, "r0", 30) == Delivery(30, "r0", "red", "area1")
    put = SkillEvent(2.0, "put_down", "white", "field", None, 2)
    assert delivery_of(put, "a4", 10) == Delivery(10, "a4", "white", "field")
    others = [k for k in SKILL_EVENT_KINDS if k not in DELIVERY_KINDS]
    assert "picked" in others and "dropped" in others
    for kind in others:
        assert delivery_of(SkillEvent(0.0, kind, "red", "area1", 0, 0), "r0", 1) is None


def test_a_put_down_counts_for_the_field_whatever_area_it_names() -> None:
    odd = SkillEvent(0.0, "put_down", "green", None)
    assert delivery_of(odd, "r1", 5) == Delivery(5, "r1", "green", "field")
    unknown = SkillEvent(0.0, "placed", None, "area2", 0)
    assert delivery_of(unknown, "r1", 5) == Delivery(5, "r1", "?", "area2")
