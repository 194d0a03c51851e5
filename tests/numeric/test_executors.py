"""Sweeps give bit-identical arrays on the serial executor, a process pool and a Dask cluster."""

import concurrent.futures as cf
import importlib.util

import numpy as np
import pytest

from gearsym import GearParams, InputError
from gearsym.numeric.sweeps.executors import SerialExecutor, make_executor, process_executor
from gearsym.numeric.sweeps.sweep import bifurcation_sweep, map2d

BASE = GearParams()
VALS = np.linspace(0.05, 0.1, 14)
HAVE_DASK = importlib.util.find_spec("distributed") is not None


def _runs(executor):
    s = bifurcation_sweep(BASE, "f_av", VALS, transient=120, record=30, lyapunov=True,
                          chunk_size=3, executor=executor)
    h = bifurcation_sweep(BASE, "f_av", VALS[::2], transient=60, record=10, sweep="both",
                          chunk_size=2, executor=executor)
    m = map2d(BASE, "f_av", VALS[:4], "omega", [0.58, 0.61, 0.64], periods=40, transient=20,
              chunk_size=2, executor=executor)
    return s, h, m


def _assert_same(a, b):
    s1, h1, m1 = a
    s2, h2, m2 = b
    for k in ("values", "points", "lyapunov", "period", "motion", "status", "direction"):
        assert np.array_equal(getattr(s1, k), getattr(s2, k)), k
        if k != "lyapunov":
            assert np.array_equal(getattr(h1, k), getattr(h2, k)), k
    for k in ("lyapunov", "period", "motion", "status"):
        assert np.array_equal(getattr(m1, k), getattr(m2, k)), k


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixture `serial_runs` is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("numeric/test_executors")


@pytest.fixture(scope="module")
def serial_runs():
    return _runs(SerialExecutor())


def test_serial_executor_semantics():
    with SerialExecutor() as ex:
        assert ex.submit(pow, 3, 4).result() == 81
        fut = ex.submit(int, "x")
        assert fut.done() and isinstance(fut.exception(), ValueError)
        assert list(ex.map(abs, [-1, -2])) == [1, 2]
    with pytest.raises(RuntimeError):
        ex.submit(pow, 1, 1)
    assert serial_default_is_serial()


def serial_default_is_serial():
    with make_executor() as ex:
        return isinstance(ex, SerialExecutor)


def test_process_pool_matches_serial(serial_runs):
    with process_executor(2) as ex:
        assert isinstance(ex, cf.ProcessPoolExecutor)
        _assert_same(serial_runs, _runs(ex))


@pytest.mark.skipif(not HAVE_DASK, reason="dask.distributed not installed")
def test_dask_local_cluster_matches_serial(serial_runs):
    from distributed import Client, LocalCluster

    # the scheduler's HTTP server on a free loopback port: with dashboard_address=None it
    # takes 8787, and a second cluster at the same time (another pytest-xdist worker's)
    # finds it in use and warns, an error here
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address="127.0.0.1:0",
                      scheduler_kwargs={"dashboard": False}) as cluster:
        with Client(cluster) as client:
            _assert_same(serial_runs, _runs(client.get_executor()))


def test_executor_option_errors():
    with pytest.raises(InputError, match="workers"):
        with make_executor(workers=0):
            pass
    with pytest.raises(InputError, match="not both"):
        with make_executor(workers=2, scheduler="tcp://127.0.0.1:8786"):
            pass
