"""A rogue node for the attack tests: a node of its own (own rclpy context) in /uav1 on the run's domain, with
no key, that attacks as the flight goes, on a thread beside the run. A subclass writes :meth:`attack`."""
from __future__ import annotations

import threading
from collections import Counter


class RogueNode(threading.Thread):
    def __init__(self, domain_id: int):
        super().__init__(daemon=True)
        self.domain_id = domain_id
        self.sent: Counter[str] = Counter()  # what was sent, by the reason its receiver must give
        self.stop = threading.Event()
        self.error: BaseException | None = None

    def run(self) -> None:
        import rclpy

        from uav_interfaces.executor import StaticSingleThreadedExecutor

        context = rclpy.Context()
        try:
            rclpy.init(context=context, domain_id=self.domain_id)
            node = rclpy.create_node("rogue", namespace="/uav1", context=context)
            self.executor = StaticSingleThreadedExecutor(context=context)
            self.executor.add_node(node)
            try:
                self.attack(node)
            finally:
                node.destroy_node()
        except BaseException as exc:  # noqa: BLE001  (reported by the test)
            self.error = exc
        finally:
            rclpy.try_shutdown(context=context)

    def spin(self, until) -> None:
        """Serve the rogue's subscriptions until ``until()`` (or the test stops it)."""
        while not until() and not self.stop.is_set():
            self.executor.spin_once(timeout_sec=0.01)

    def attack(self, node) -> None:
        raise NotImplementedError
