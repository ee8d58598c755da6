"""The lock-step barrier: each peer's window, and the end of a flight (uav_interfaces/lockstep.py)."""
import pytest

from uav_interfaces.lockstep import AckSchedule, LockstepBarrier

pytestmark = pytest.mark.fast


def test_the_clock_runs_at_most_each_peers_window_ahead():
    barrier = LockstepBarrier({"estimator": 0.05, "cloud": 1.0})
    assert barrier.waiting_for(0.01) == ["cloud", "estimator"]  # nobody has reported yet
    barrier.ack("estimator", 0.98, 1.0)
    barrier.ack("cloud", 0.5, 0.5)
    assert barrier.may_advance_to(1.03)
    assert barrier.waiting_for(1.04) == ["estimator"]
    assert barrier.waiting_for(1.6) == ["cloud", "estimator"]
    barrier.ack("estimator", 0.5, 0.52)  # an older, late report never moves a peer back
    assert barrier.may_advance_to(1.03)
    barrier.ack("stranger", 100.0, 100.0)  # not a peer
    assert barrier.waiting_for(1.6) == ["cloud", "estimator"]


def test_the_flight_ends_when_every_peer_has_handled_the_last_tick():
    barrier = LockstepBarrier({"estimator": 0.05, "cloud": 1.0})
    barrier.ack("estimator", 9.98, 10.0)  # processes 20 ms behind the tick it heard
    barrier.ack("cloud", 9.9, 9.9)
    assert barrier.may_advance_to(10.0) and not barrier.heard(10.0)
    barrier.ack("cloud", 10.0, 10.0)
    assert barrier.heard(10.0)


def test_a_slow_peer_acknowledges_every_period_and_a_tick_heard_again_at_once():
    acks = AckSchedule(0.1)
    heard = [t / 100 for t in range(0, 26)]
    assert [t for t in heard if acks.due(t)] == [0.0, 0.1, 0.2]
    assert acks.due(0.25)  # the same tick again: the source waits on it
    assert not acks.due(0.26) and acks.due(0.27, now=True)
