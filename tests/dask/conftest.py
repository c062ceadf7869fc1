"""One real ``dask.distributed.LocalCluster`` (2 worker processes, 1 thread each) shared by the
tests of this folder, closed at the end; every wait on it is bounded."""

import logging

import pytest

distributed = pytest.importorskip("dask.distributed", reason="posekit[dask] is a test requirement")

WAIT_S = 120  # seconds: a bound on every wait (a loaded 2-core machine is slow)


@pytest.fixture(scope="session")
def cluster():
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.CRITICAL,
    ) as c:
        yield c


@pytest.fixture
def client(cluster):
    """A client of the shared cluster, with both workers up (a test may have killed one)."""
    with distributed.Client(cluster, timeout=WAIT_S) as c:
        c.wait_for_workers(2, timeout=WAIT_S)
        yield c
