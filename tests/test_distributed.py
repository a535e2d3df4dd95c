"""Loaded modules pickle (loaded again from their folder, or from the files they carry), and
batched functions take dask arrays chunked along the states; on a two-worker LocalCluster
(processes) the results equal the local batch exactly."""
import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import symdyn
from symdyn.errors import InputShapeError

ROOT = Path(__file__).resolve().parent.parent


def copy_module(tmp_path, name="puma560"):
    target = tmp_path / "modules" / name
    shutil.copytree(ROOT / "generated" / name, target,
                    ignore=shutil.ignore_patterns("__pycache__"))
    return target


def states(count, n=6, seed=41):
    return np.random.default_rng(seed).uniform(-1, 1, (3, count, n))


@pytest.mark.parametrize("backend", ["c", "numba"])
def test_pickle_round_trip_in_process(backend):
    dynamics = symdyn.runtime.load(ROOT / "generated" / "puma560", backend=backend)
    again = pickle.loads(pickle.dumps(dynamics))
    assert again.backend == backend and again.name == "puma560"
    q, dq, ddq = states(20)
    np.testing.assert_array_equal(again.tau(q, dq, ddq), dynamics.tau(q, dq, ddq))
    np.testing.assert_array_equal(again.fd(q[0], dq[0], ddq[0]),
                                  dynamics.fd(q[0], dq[0], ddq[0]))
    assert pickle.loads(pickle.dumps(dynamics)) is again        # loaded once per process


UNPICKLE = """
import pickle, sys
import numpy as np
dynamics = pickle.loads(sys.stdin.buffer.read())
q, dq, ddq = np.random.default_rng(41).uniform(-1, 1, (3, 20, 6))
sys.stdout.write(dynamics.tau(q, dq, ddq).tobytes().hex())
"""


def unpickle_elsewhere(blob, cache):
    environment = dict(os.environ, SYMDYN_CACHE_DIR=str(cache))
    result = subprocess.run([sys.executable, "-c", UNPICKLE], input=blob, capture_output=True,
                            env=environment, timeout=600)
    assert result.returncode == 0, result.stderr.decode()
    return np.frombuffer(bytes.fromhex(result.stdout.decode()))


def test_pickle_to_another_process_and_from_carried_files(tmp_path):
    folder = copy_module(tmp_path)
    dynamics = symdyn.runtime.load(folder, backend="c")
    expected = dynamics.tau(*states(20)).ravel()
    blob = pickle.dumps(dynamics)
    np.testing.assert_array_equal(unpickle_elsewhere(blob, tmp_path / "other"), expected)
    shutil.rmtree(folder)            # the folder is gone (another machine): carried files
    np.testing.assert_array_equal(unpickle_elsewhere(blob, tmp_path / "third"), expected)
    copies = list((tmp_path / "third").rglob("puma560_dynamics.c"))
    assert copies and "pickled" in str(copies[0])


def test_a_changed_folder_is_not_trusted(tmp_path):
    """If the folder now holds other files, the carried ones are used (same results)."""
    folder = copy_module(tmp_path)
    dynamics = symdyn.runtime.load(folder, backend="c")
    expected = dynamics.tau(*states(20)).ravel()
    blob = pickle.dumps(dynamics)
    source = folder / "puma560_core.c"
    assert "9.81" in source.read_text()
    source.write_text(source.read_text().replace("9.81", "1.62"))     # the Moon
    np.testing.assert_array_equal(unpickle_elsewhere(blob, tmp_path / "other"), expected)


def test_dask_arrays_give_dask_arrays():
    da = pytest.importorskip("dask.array")
    dynamics = symdyn.runtime.load(ROOT / "generated" / "puma560", backend="c")
    q, dq, ddq = states(1000)
    Q, DQ, DDQ = (da.from_array(x, chunks=(300, 6)) for x in (q, dq, ddq))
    tau = dynamics.tau(Q, DQ, DDQ)
    assert isinstance(tau, da.Array) and tau.chunks == ((300, 300, 300, 100), (6,))
    np.testing.assert_array_equal(tau.compute(), dynamics.tau(q, dq, ddq))
    mass = dynamics.M(Q)
    assert mass.shape == (1000, 6, 6)
    np.testing.assert_array_equal(mass.compute(), dynamics.M(q))
    np.testing.assert_array_equal(dynamics.V(Q).compute(), dynamics.V(q))
    mixed = dynamics.fd(Q, dq, DDQ, threads=2)                 # numpy and dask together
    np.testing.assert_array_equal(mixed.compute(), dynamics.fd(q, dq, ddq))
    with pytest.raises(InputShapeError, match="out="):
        dynamics.tau(Q, DQ, DDQ, out=np.empty((1000, 6)))
    with pytest.raises(InputShapeError, match="chunked along"):
        dynamics.g(da.from_array(q[0], chunks=3))
    with pytest.raises(InputShapeError, match="expected shape"):
        dynamics.C(Q, da.from_array(dq[:999], chunks=(300, 6)))


def test_a_two_worker_local_cluster_gives_the_local_results():
    distributed = pytest.importorskip("distributed")
    da = pytest.importorskip("dask.array")
    dynamics = symdyn.runtime.load(ROOT / "generated" / "puma560", backend="c")
    q, dq, ddq = states(4000)
    Q, DQ, DDQ = (da.from_array(x, chunks=(1000, 6)) for x in (q, dq, ddq))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        tau, fd = client.compute([dynamics.tau(Q, DQ, DDQ), dynamics.fd(Q, DQ, DDQ)],
                                 sync=True)
        workers = client.run(os.getpid)
    assert len(set(workers.values()) - {os.getpid()}) == 2
    np.testing.assert_array_equal(tau, dynamics.tau(q, dq, ddq))
    np.testing.assert_array_equal(fd, dynamics.fd(q, dq, ddq))
