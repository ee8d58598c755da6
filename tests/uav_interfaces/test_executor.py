"""The graph's executor runs what rclpy's runs: every message in order, one callback per spin, entities
created and destroyed while it spins, the parameter services, and it refuses what it does not run; it
counts what it took per topic."""
from __future__ import annotations

import threading

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.fast]


@pytest.fixture
def context(domain_id):
    import rclpy

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    yield context
    rclpy.try_shutdown(context=context)


@pytest.fixture
def spun(context):
    """Makes a node ``name`` in a fresh StaticSingleThreadedExecutor: (node, executor); both go at the end."""
    from rclpy.node import Node

    from uav_interfaces.executor import StaticSingleThreadedExecutor

    made = []

    def make(name: str):
        node, executor = Node(name, context=context), StaticSingleThreadedExecutor(context=context)
        executor.add_node(node)
        made.append((node, executor))
        return node, executor

    yield make
    for node, executor in made:
        executor.shutdown()
        node.destroy_node()


def _spin_until(executor, condition, spins: int = 2000) -> None:
    for _ in range(spins):
        if condition():
            return
        executor.spin_once(timeout_sec=0.01)
    raise AssertionError("the executor never ran the expected callbacks")


def test_every_message_arrives_in_order_one_callback_per_spin(spun):
    from std_msgs.msg import Int32

    node, executor = spun("talker")
    a, b = [], []
    node.create_subscription(Int32, "a", lambda m: a.append(m.data), 100)
    node.create_subscription(Int32, "b", lambda m: b.append(m.data), 100)
    pub_a, pub_b = node.create_publisher(Int32, "a", 100), node.create_publisher(Int32, "b", 100)
    _spin_until(executor, lambda: pub_a.get_subscription_count() and pub_b.get_subscription_count())
    for i in range(50):
        pub_a.publish(Int32(data=i))
        pub_b.publish(Int32(data=-i))
    before = len(a) + len(b)
    executor.spin_once(timeout_sec=1.0)
    assert len(a) + len(b) == before + 1
    _spin_until(executor, lambda: len(a) == len(b) == 50)
    assert a == list(range(50)) and b == [-i for i in range(50)]
    assert executor.taken == {"/a": 50, "/b": 50}  # what it took, per topic


def test_a_subscription_made_or_destroyed_while_it_spins_is_picked_up_or_dropped(spun):
    from std_msgs.msg import Int32

    node, executor = spun("late")
    executor.spin_once(timeout_sec=0.0)  # the entities are collected once here
    got, gone = [], []
    node.create_subscription(Int32, "late", lambda m: got.append(m.data), 10)
    doomed = node.create_subscription(Int32, "late", lambda m: gone.append(m.data), 10)
    pub = node.create_publisher(Int32, "late", 10)
    _spin_until(executor, lambda: pub.get_subscription_count() == 2)
    pub.publish(Int32(data=1))
    _spin_until(executor, lambda: got == [1] and gone == [1])
    node.destroy_subscription(doomed)
    pub.publish(Int32(data=2))
    _spin_until(executor, lambda: got == [1, 2])
    for _ in range(20):
        executor.spin_once(timeout_sec=0.01)
    assert gone == [1]


def test_a_nodes_parameters_are_set_through_its_service_while_it_spins(context, spun):
    from rcl_interfaces.srv import SetParameters
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    node, executor = spun("served")
    node.declare_parameter("rate", 1.0)
    caller = Node("caller", context=context)
    client = caller.create_client(SetParameters, "/served/set_parameters")
    stop = threading.Event()

    def spin() -> None:
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.01)

    spinner = threading.Thread(target=spin)
    spinner.start()
    try:
        client_executor = SingleThreadedExecutor(context=context)
        client_executor.add_node(caller)
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(SetParameters.Request(parameters=[Parameter("rate", value=4.0).to_parameter_msg()]))
        client_executor.spin_until_future_complete(future, timeout_sec=10.0)
        assert future.result() is not None and future.result().results[0].successful
    finally:
        stop.set()
        spinner.join()
    assert node.get_parameter("rate").value == 4.0
    client_executor.shutdown()
    caller.destroy_node()


def test_a_node_with_a_service_client_is_refused_by_name(spun):
    from rcl_interfaces.srv import SetParameters

    node, executor = spun("asker")
    node.create_client(SetParameters, "/elsewhere/set_parameters")
    with pytest.raises(ValueError, match="/asker has service clients"):
        executor.spin_once(timeout_sec=0.0)


def test_a_task_that_awaits_a_future_finishes_once_the_future_is_set(spun):
    from rclpy.task import Future

    _, executor = spun("tasks")
    future = Future(executor=executor)

    async def waits() -> int:
        return await future + 1

    task = executor.create_task(waits)
    for _ in range(5):
        executor.spin_once(timeout_sec=0.01)
    assert not task.done()
    future.set_result(6)
    _spin_until(executor, task.done)
    assert task.result() == 7
