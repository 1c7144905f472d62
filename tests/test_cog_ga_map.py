"""Cognitive map: place/object nodes, weighted edges, history and observation chains."""

from __future__ import annotations

import numpy as np
import pytest

from agents.cog_ga.cognitive_map import CognitiveMap
from agents.cog_ga.describer import WaypointDescription


def _desc(i, heading, dist, room, cats):
    d = WaypointDescription(i, heading, dist, "", list(cats), list(cats), room=room)
    from agents.cog_ga.describer import direction_name

    d.direction = direction_name(heading)
    return d


def test_graph_contents_and_chains():
    m = CognitiveMap()
    m.add_place("bedroom", ["bed", "lamp"])
    offered = [_desc(0, 0.0, 2.0, "hallway", ["door"]), _desc(1, np.pi / 2, 1.0, "bedroom", ["wardrobe"])]
    m.add_candidates(offered)
    m.move(0.0, 2.0, chosen=0)
    m.add_place("hallway", ["painting"])
    m.link_last_move()
    g = m.graph
    assert g.nodes[("place", 0)]["t"] == 0 and g.nodes[("place", 1)]["xy"] == [2.0, 0.0]
    assert g.edges[("place", 0), ("object", 0, "bed")]["weight"] == 1.0
    e = g.edges[("place", 0), ("place", 1)]
    assert e["distance"] == 2.0 and e["direction"] == 1
    assert m.history_chain() == "Go Front, Is hallway, See painting"
    assert m.observation_chain() == "In Left, See: wardrobe, Is: bedroom"  # seen, not taken
    snap = m.to_dict()
    assert [p["id"] for p in snap["places"]] == ["p0", "p1"] and snap["edges"][0]["u"] == "p0"


def test_revisit_proximity_flags_going_back():
    m = CognitiveMap()
    m.add_place("kitchen", [])
    m.move(0.0, 2.0)
    m.add_place("hallway", [])
    m.link_last_move()
    assert m.visit_proximity(np.pi, 2.0) == pytest.approx(1.0)  # straight back onto the start
    assert m.visit_proximity(0.0, 2.0) == 0.0
