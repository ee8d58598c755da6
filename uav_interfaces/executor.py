"""A single-threaded executor that collects its entities once, as rclcpp's StaticSingleThreadedExecutor does.

rclpy's SingleThreadedExecutor rebuilds its wait set in Python before every wait: it filters every
entity of every node through its callback group, enters each handle as a context, wraps every callback
in a Task, and triggers its own guard condition after each one, so that the next wait returns at once.
For the graph's nodes, which take a few hundred messages per second of sim time each, that is most of
a process's CPU time (measured with ``cProfile`` over nominal: ``_wait_for_ready_callbacks`` took a
third of the estimator's and half of the cloud's).

This executor collects the entities of its nodes, with the work each one's readiness calls for, only
when it is woken (a node added or removed, an entity created or destroyed: rclpy's nodes wake their
executor then), and re-adds their handles to one reused wait set before each wait. What it runs is what
rclpy's runs, in the same order (per node: timers, subscriptions, guard conditions, services,
waitables), one message per ready subscription per wait, and :meth:`spin_once` runs one callback, as
rclpy's does; tasks (:meth:`create_task`) run after each wait until they are done. What it leaves out:
callback groups (one thread runs every callback, so none can overlap another), coroutine callbacks, and
service clients (a node with a client is refused, with its name).
"""
from __future__ import annotations

import time
from collections import Counter, deque
from typing import Callable

from rclpy.exceptions import InvalidHandle
from rclpy.context import Context
from rclpy.executors import Executor, ExternalShutdownException, TimeoutObject
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription
from rclpy.utilities import timeout_sec_to_nsec
from rclpy.waitable import NumberOfEntities, Waitable


class StaticSingleThreadedExecutor(Executor):
    """Runs every callback of its nodes in the thread that spins it."""

    def __init__(self, *, context: Context | None = None) -> None:
        super().__init__(context=context)
        self._ready: deque[Callable[[], None]] = deque()  # work the last wait found, not yet run
        self._entities: _Entities | None = None  # None: collect at the next wait
        self.taken: Counter[str] = Counter()  # messages taken per topic: what DDS delivered to this process

    def wake(self) -> None:
        """Something changed (a node came or went, an entity was created or destroyed: rclpy's nodes and
        ``add_node``/``remove_node`` call this): collect the entities again before the next wait."""
        self._entities = None
        super().wake()

    def spin_once(self, timeout_sec: float | None = None) -> None:
        """Run one ready callback, waiting up to ``timeout_sec`` (None: forever, 0: not at all) for one."""
        if not self._ready and not self._is_shutdown:
            self._wait(timeout_sec_to_nsec(timeout_sec))
        if self._ready:
            with self._work_tracker:
                try:
                    self._ready.popleft()()
                except InvalidHandle:  # its entity was destroyed after the wait found it ready
                    pass

    def spin_all(self, max_duration: float) -> int:
        """Run every callback that is ready, waiting for none, until a wait finds nothing or ``max_duration``
        seconds have passed (rclcpp's ``spin_all``); returns how many ran. A backlog on one topic (a flood of
        plans, one taken per wait) is worked off before the caller goes on, not one message per call."""
        end, ran = time.monotonic() + max_duration, 0
        while not self._is_shutdown and time.monotonic() < end:
            if not self._ready:
                self._wait(0)
                if not self._ready:
                    break
            self.spin_once(0.0)
            ran += 1
        return ran

    def spin_once_until_future_complete(self, future, timeout_sec: float | TimeoutObject | None = None) -> None:
        future.add_done_callback(lambda _: self.wake())
        self.spin_once(timeout_sec.timeout if isinstance(timeout_sec, TimeoutObject) else timeout_sec)

    def _wait(self, timeout_nsec: int) -> None:
        entities = self._entities
        if entities is None:
            entities = self._entities = _Entities(self.get_nodes(), self._context, self.taken)
        wait_set = entities.wait_set
        wait_set.clear_entities()
        for handle in entities.subscriptions:
            wait_set.add_subscription(handle)
        for handle in entities.timers:
            wait_set.add_timer(handle)
        for handle in entities.services:
            wait_set.add_service(handle)
        for handle in (*entities.guards, self._guard.handle, self._sigint_gc.handle):
            wait_set.add_guard_condition(handle)
        for waitable in entities.waitables:
            waitable.add_to_wait_set(wait_set)
        wait_set.wait(timeout_nsec)
        if self._is_shutdown:
            return
        if not self._context.ok():
            raise ExternalShutdownException()
        self._ready.extend(entities.ready(wait_set))
        self._ready.extend(self._pending_tasks())

    def _pending_tasks(self) -> list[Callable[[], None]]:
        """The tasks created with :meth:`create_task` that are neither done nor running."""
        with self._tasks_lock:
            self._tasks = [entry for entry in self._tasks if not entry[0].done()]
            return [task for task, _, _ in self._tasks if not task.executing()]


KINDS = ("timer", "subscription", "guard_condition", "service")


class _Entities:
    """The entities of ``nodes``, their handles, one wait set sized for them, and the work of each, in
    rclpy's order: (kind, the handle's pointer or the waitable, the work to run when it is ready)."""

    def __init__(self, nodes, context, taken: Counter[str]):
        for node in nodes:
            if list(node.clients):
                raise ValueError(f"node {node.get_fully_qualified_name()} has service clients, which "
                                 "StaticSingleThreadedExecutor does not run: use rclpy's executor for it")
        self.subscriptions = [s.handle for n in nodes for s in n.subscriptions]
        self.timers = [t.handle for n in nodes for t in n.timers]
        self.services = [s.handle for n in nodes for s in n.services]
        self.guards = [g.handle for n in nodes for g in n.guards]
        self.waitables = [w for n in nodes for w in n.waitables]
        events = sum((w.get_num_entities() for w in self.waitables), NumberOfEntities())
        self.wait_set = _rclpy.WaitSet(
            len(self.subscriptions) + events.num_subscriptions, len(self.guards) + 2 + events.num_guard_conditions,
            len(self.timers) + events.num_timers, events.num_clients, len(self.services) + events.num_services,
            events.num_events, context.handle)
        self.work: list[tuple[str, int | Waitable, Callable[[], None]]] = []
        for n in nodes:
            self.work += [("timer", t.handle.pointer, _timer(t)) for t in n.timers]
            self.work += [("subscription", s.handle.pointer, _subscription(s, taken)) for s in n.subscriptions]
            self.work += [("guard_condition", g.handle.pointer, g.callback) for g in n.guards if g.callback]
            self.work += [("service", s.handle.pointer, _service(s)) for s in n.services]
            self.work += [("waitable", w, _waitable(w)) for w in n.waitables]

    def ready(self, wait_set) -> list[Callable[[], None]]:
        """The work of every entity ``wait_set`` found ready, in rclpy's order."""
        found = {kind: set(wait_set.get_ready_entities(kind)) for kind in KINDS}
        return [run for kind, key, run in self.work
                if (key.is_ready(wait_set) if isinstance(key, Waitable) else key in found[kind])]


def _subscription(sub, counts: Counter[str]) -> Callable[[], None]:
    message_only = sub._callback_type is Subscription.CallbackType.MessageOnly
    topic = sub.topic_name

    def run() -> None:
        taken = sub.handle.take_message(sub.msg_type, sub.raw)
        if taken is not None:
            counts[topic] += 1
            if message_only:
                sub.callback(taken[0])
            else:
                sub.callback(*taken)
    return run


def _timer(timer) -> Callable[[], None]:
    def run() -> None:
        if timer.handle.is_timer_ready():
            timer.handle.call_timer()
            timer.callback()
    return run


def _service(srv) -> Callable[[], None]:
    def run() -> None:
        request, header = srv.handle.service_take_request(srv.srv_type.Request)
        if header is not None:
            srv.send_response(srv.callback(request, srv.srv_type.Response()), header)
    return run


def _waitable(waitable) -> Callable[[], None]:
    def run() -> None:
        coroutine = waitable.execute(waitable.take_data())
        try:
            coroutine.send(None)
        except StopIteration:
            return
        coroutine.close()
        raise RuntimeError(f"{type(waitable).__name__}.execute awaited, which this executor does not run")
    return run
