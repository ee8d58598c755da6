"""The link model (uav_model/link.py): latency, loss at its rate and by its seed, outage, order."""
from __future__ import annotations

import math

import pytest

from uav_model.link import Link, LinkConfig

pytestmark = pytest.mark.fast


def test_messages_arrive_after_the_latency_in_order():
    link = Link(LinkConfig(latency=1.0), "up")
    for k in range(10):
        link.send(0.1 * k, k)
    assert link.deliver(0.95) == [] and link.in_flight == 10
    assert link.deliver(1.45) == [0, 1, 2, 3, 4]
    assert link.deliver(10.0) == [5, 6, 7, 8, 9] and link.delivered == 10 and link.lost == 0


def test_losses_follow_the_rate_and_the_seed():
    def lost(seed, direction="up"):
        link = Link(LinkConfig(drop=0.2, seed=seed), direction)
        return [not link.send(0.0, k) for k in range(5000)]
    a = lost(1)
    assert 0.18 < sum(a) / len(a) < 0.22
    assert lost(1) == a and lost(2) != a and lost(1, "down") != a


def test_which_message_of_a_stream_is_lost_does_not_depend_on_how_the_streams_interleave():
    """The relay takes in the topics' messages in whatever order DDS hands them over; the n-th message of a
    topic is lost or not whatever came before it on other topics."""
    def lost(order):
        link = Link(LinkConfig(drop=0.3, seed=4), "up")
        counts = {"odometry": 0, "battery": 0}
        out = set()
        for stream in order:
            counts[stream] += 1
            if not link.send(0.0, None, stream):
                out.add((stream, counts[stream]))
        return out
    one = lost(["odometry", "battery"] * 200)
    assert one == lost(["odometry"] * 200 + ["battery"] * 200) == lost(["battery", "odometry"] * 200)
    assert {n for s, n in one if s == "odometry"} != {n for s, n in one if s == "battery"}


def test_an_outage_loses_everything_inside_it_only():
    link = Link(LinkConfig(cut_from=2.0, cut_until=5.0), "down")
    sent = [link.send(t, t) for t in (1.0, 2.0, 4.9, 5.0)]
    assert sent == [True, False, False, True] and link.deliver(9.0) == [1.0, 5.0]
    forever = Link(LinkConfig(cut_from=3.0), "up")
    assert not forever.send(1e6, "x") and forever.config.cut_until == math.inf


@pytest.mark.parametrize("kwargs, field", [(dict(latency=-1.0), "latency"), (dict(latency=math.nan), "latency"),
                                           (dict(drop=1.5), "drop"), (dict(cut_from=5.0, cut_until=1.0), "cut_from")])
def test_a_bad_link_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        LinkConfig(**kwargs)
