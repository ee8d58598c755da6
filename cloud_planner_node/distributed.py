"""A fleet's predictions on Dask distributed (docs/design.md, "A fleet"): each round's flights predicted on a cluster.

:class:`DaskPredictions` is a ``predict_round`` for cloud_planner_node.fleet_planner: it sends each
vehicle's predictor to the cluster once and then, every round, submits one ``Predictor.predict`` per
flying vehicle with the very arguments the planner would run here (``CloudPlanner.prediction_request``:
belief, forecast, intended plan, samples, seed), so a prediction made on a worker is the one made here.
If the cluster fails during a round, that round is predicted here and counted (``fallbacks``): the cloud
never loses an assessment to its workers.
"""
from __future__ import annotations

from .fleet_planner import predict_here
from .planner import CloudPlanner
from .prediction import Belief, Prediction, Predictor, WindBelief


class ClusterUnavailable(RuntimeError):
    """No Dask scheduler at the address; the message names it."""


def _predict(predictor: Predictor, *request) -> Prediction:
    return predictor.predict(*request)


def connect(address: str, timeout: float = 20.0):
    """A Dask client of the scheduler at ``address`` (``tcp://HOST:8786``); ClusterUnavailable if none answers."""
    from dask.distributed import Client

    try:
        return Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise ClusterUnavailable(f"no Dask scheduler at {address!r} ({type(exc).__name__}: {exc})") from None


class DaskPredictions:
    def __init__(self, address: str, timeout: float = 20.0):
        self.client = connect(address, timeout)
        self.fallbacks = 0
        self._predictors: dict[int, object] = {}  # by planner: its predictor's future on the cluster

    def __call__(self, planners: list[CloudPlanner], requests: list[tuple[Belief, WindBelief]]) -> list[Prediction]:
        try:
            futures = [self.client.submit(_predict, self._on_cluster(p), *p.prediction_request(b, w), pure=False)
                       for p, (b, w) in zip(planners, requests)]
            return self.client.gather(futures)
        except Exception:  # noqa: BLE001 - a worker's or the scheduler's failure: this round is predicted here
            self.fallbacks += 1
            return predict_here(planners, requests)

    def _on_cluster(self, planner: CloudPlanner):
        key = id(planner)
        if key not in self._predictors:
            self._predictors[key] = self.client.scatter(planner.assessor.predictor, broadcast=True)
        return self._predictors[key]

    def close(self) -> None:
        self.client.close()
