"""A fleet's predictions on Dask (cloud_planner_node.distributed); the same flights with and without a cluster
are in tests/uav_graph/test_fleet.py."""
from __future__ import annotations

import pytest

from cloud_planner_node.distributed import ClusterUnavailable, DaskPredictions

pytestmark = pytest.mark.fast


def test_no_scheduler_at_the_address_is_named():
    with pytest.raises(ClusterUnavailable, match="tcp://127.0.0.1:9"):
        DaskPredictions("tcp://127.0.0.1:9", timeout=1.0)
