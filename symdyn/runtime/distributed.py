"""Loaded modules across processes and machines: pickling, and dask arrays.

A loaded module pickles as *how to load it again*: its folder, backend, compiler options,
a sha256 of its generated files and (by default) those files themselves.  Unpickled in
another process, it is loaded from the same folder if that folder holds the same files,
else from a copy of the carried files written into that machine's cache; the library is
compiled there if its cache lacks it (with that machine's flags: ``-march=native`` is
resolved on the worker).  Each process keeps the modules it has loaded, so a worker that
receives the module with every task loads it once.

Batched functions given dask arrays chunked along the states return dask arrays
(``dask.array.map_blocks``, one call of the batched function per block), so the same code
runs on dask's threaded scheduler, a ``LocalCluster`` or a ``dask.distributed`` cluster::

    from dask.distributed import Client
    client = Client("tcp://scheduler:8786")      # or Client(LocalCluster(n_workers=4))
    Q = dask.array.from_array(q, chunks=(100_000, dyn.n))
    tau = dyn.tau(Q, DQ, DDQ).compute()          # (N, n), computed on the workers

dask is the optional extra ``symdyn[distributed]``.
"""
from __future__ import annotations

import hashlib
import threading
from pathlib import Path

import numpy as np

from ..errors import InputShapeError, SymdynError
from ..files import read_regular_file, write_atomic

_loaded: dict = {}
_lock = threading.Lock()


def folder_files(folder: Path, names) -> dict:
    """``{file name: bytes}`` of the files ``names`` of ``folder`` (``OSError`` if one is
    missing or not a regular file)."""
    return {file: read_regular_file(Path(folder) / file) for file in names}


def backend_file_names(manifest: dict, backend: str) -> list:
    """``manifest.json`` and the files ``backend`` loads (the manifest's ``targets``)."""
    return ["manifest.json", *manifest["targets"][backend]]


def files_digest(files: dict) -> str:
    digest = hashlib.sha256()
    for file in sorted(files):
        digest.update(file.encode() + b"\0" + hashlib.sha256(files[file]).digest())
    return digest.hexdigest()


def origin_of(folder: Path, manifest: dict, backend: str, compiler, flags, cache_dir,
              extension: bool, carry_files: bool = True) -> dict:
    """What :func:`restore_dynamics` needs to load a module again (kept on the loaded
    module)."""
    names = backend_file_names(manifest, backend)
    files = folder_files(folder, names)
    return {"folder": str(Path(folder).resolve()), "name": manifest["robot"],
            "file_names": names, "backend": backend,
            "compiler": compiler, "flags": None if flags is None else list(flags),
            "cache_dir": None if cache_dir is None else str(cache_dir),
            "extension": extension, "digest": files_digest(files),
            "files": files if carry_files else None}


def restore_dynamics(state: dict, load):
    """Load a pickled module again with ``load`` (:func:`symdyn.runtime.load`), once per
    process and module."""
    key = (state["digest"], state["backend"], state["compiler"],
           tuple(state["flags"] or ()), state["flags"] is None, state["extension"])
    with _lock:
        dynamics = _loaded.get(key)
        if dynamics is None:
            dynamics = _loaded[key] = _load_again(state, load)
    return dynamics


def _load_again(state: dict, load):
    from .compiler import cache_root
    folder = Path(state["folder"])
    try:
        same = files_digest(folder_files(folder, state["file_names"])) == state["digest"]
    except OSError:
        same = False
    cache_dir = state["cache_dir"]
    if cache_dir is not None and not Path(cache_dir).is_dir():
        cache_dir = None
    if not same:
        if not state.get("files"):
            raise SymdynError(f"cannot load {state['name']} here: {folder} does not hold the "
                              "generated files the module was loaded from (digest "
                              f"{state['digest'][:16]}), and the pickle does not carry them")
        copy = (Path(cache_dir) if cache_dir else cache_root()) / "pickled" \
            / state["digest"][:24] / state["name"]
        try:
            intact = files_digest(folder_files(copy, state["files"])) == state["digest"]
        except OSError:
            intact = False
        if not intact:
            for file, data in state["files"].items():
                write_atomic(copy / Path(file).name, data)
        folder = copy
    return load(folder, backend=state["backend"], compiler=state["compiler"],
                flags=state["flags"], cache_dir=cache_dir, extension=state["extension"])


# ---- dask ---------------------------------------------------------------------------

def _block(dynamics, function, params, threads, *blocks):
    """One block of a dask computation: the batched function on a block of states."""
    return dynamics.call(function, *blocks, params=params, threads=threads)


def dask_call(dynamics, function: str, inputs, params, threads: int, return_status: bool,
              out):
    """``dynamics.call`` on dask arrays (N, n) chunked along the states: a dask array of
    the (N, ...) results, computed block by block wherever dask runs the blocks."""
    try:
        import dask
        import dask.array as da
    except ImportError:
        raise SymdynError("dask arrays need dask (pip install 'symdyn[distributed]')") \
            from None
    spec = dynamics._functions[function]
    if out is not None:
        raise InputShapeError(f"{function}: out= cannot be used with dask arrays")
    if return_status:
        raise SymdynError(f"{function} returns a count besides its result; call it on numpy "
                          "blocks instead of dask arrays")
    sizes = spec["sizes_tuple"]
    reference = next(x for x in inputs if hasattr(x, "__dask_graph__"))
    if reference.ndim != 2:
        raise InputShapeError(f"{function}: dask arrays must be (N, n) batches chunked along "
                              f"the states; got shape {reference.shape}")
    arrays = []
    for value, size, name in zip(inputs, sizes, spec["inputs"]):
        if not hasattr(value, "__dask_graph__"):
            value = da.from_array(np.asarray(value, dtype=np.float64),
                                  chunks=(reference.chunks[0], -1))
        if value.dtype != np.float64:
            raise InputShapeError(f"{name}: expected a float64 array, got dtype {value.dtype}")
        if value.ndim != 2 or value.shape[1] != size or value.shape[0] != reference.shape[0]:
            raise InputShapeError(f"{name}: expected shape ({reference.shape[0]}, {size}) like "
                                  f"the other inputs, got {value.shape}")
        arrays.append(value.rechunk({0: reference.chunks[0], 1: -1}))
    parameters = dynamics._parameters(params)
    shape = spec["shape_tuple"]
    chunks = (reference.chunks[0],) + tuple((extent,) for extent in shape)
    new_axis = list(range(2, 1 + len(shape))) or None
    origin = dynamics.origin
    identity = origin["state"]["digest"] if origin else f"{id(dynamics):x}"
    handle = dask.delayed(dynamics, name=f"symdyn-{dynamics.name}-{dynamics.backend}-"
                                         f"{identity[:16]}")
    token = dask.base.tokenize(identity, dynamics.backend, function, parameters, threads,
                               *arrays)
    return da.map_blocks(_block, handle, function, parameters, threads, *arrays,
                         dtype=np.float64, chunks=chunks, new_axis=new_axis,
                         meta=np.empty((0,) * (1 + len(shape))),
                         name=f"symdyn-{dynamics.name}-{function}-{token}")
