"""A safe wire format for the values a graded function takes and returns: JSON, never pickle.

The grader sends a student's function its arguments and reads back what it returned across a
process boundary, from a process it does not trust. Only plain values cross: ``None``, bools,
numbers, strings, lists, tuples, string-keyed dicts, numeric NumPy arrays (dtype, shape and
bytes) and scipy ``Rotation`` objects (as scalar-last quaternions). :func:`decode` builds
nothing else, checks every array's byte count against its shape and bounds the total size,
so a hostile reply can give a wrong answer but cannot run code or exhaust memory.

>>> import numpy as np
>>> decode(encode((np.arange(3.0), 2, "x")))
(array([0., 1., 2.]), 2, 'x')
"""
from __future__ import annotations

import base64
import json

import numpy as np

#: The largest reply, in bytes of JSON, that :func:`decode` reads (a result array of ~48 MB).
MAX_BYTES = 64 * 2**20
_KINDS = "biufc"  # bool, signed, unsigned, float, complex


class WireError(ValueError):
    """A value that cannot cross: not a plain value, or a malformed or oversized reply."""


def _pack(value):
    from scipy.spatial.transform import Rotation

    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, np.generic):
        return _pack(value.item())
    if isinstance(value, Rotation):
        return {"__rot__": _pack(value.as_quat()), "single": bool(value.single)}
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in _KINDS:
            raise WireError(f"an array of {value.dtype} (only numbers and booleans are compared)")
        arr = np.ascontiguousarray(value)
        return {"__nd__": arr.dtype.str, "shape": list(arr.shape), "b64": base64.b64encode(arr.tobytes()).decode()}
    if isinstance(value, tuple):
        return {"__tuple__": [_pack(v) for v in value]}
    if isinstance(value, list):
        return [_pack(v) for v in value]
    if isinstance(value, dict) and all(isinstance(k, str) for k in value):
        return {"__dict__": {k: _pack(v) for k, v in value.items()}}
    raise WireError(f"a {type(value).__name__} (return a NumPy array, a number or a scipy Rotation)")


def encode(value) -> str:
    """One line of JSON for ``value`` (a plain value as the module says); :class:`WireError` otherwise."""
    return json.dumps(_pack(value), separators=(",", ":"))


def _unpack(obj, budget: list):
    from scipy.spatial.transform import Rotation

    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    if isinstance(obj, list):
        return [_unpack(v, budget) for v in obj]
    if not isinstance(obj, dict):
        raise WireError(f"unexpected {type(obj).__name__}")
    if "__nd__" in obj:
        dtype = np.dtype(str(obj["__nd__"]))
        shape = tuple(int(n) for n in obj["shape"])
        if dtype.kind not in _KINDS or dtype.hasobject or any(n < 0 for n in shape):
            raise WireError(f"an array of {dtype} with shape {shape}")
        data = base64.b64decode(obj["b64"], validate=True)
        if len(data) != int(np.prod(shape, dtype=np.int64)) * dtype.itemsize:
            raise WireError(f"an array whose {len(data)} bytes do not fill its shape {shape}")
        budget[0] -= len(data)
        if budget[0] < 0:
            raise WireError(f"a reply larger than {MAX_BYTES // 2**20} MB")
        return np.frombuffer(data, dtype=dtype).reshape(shape).copy()
    if "__rot__" in obj:
        quat = np.asarray(_unpack(obj["__rot__"], budget), dtype=float)
        rot = Rotation.from_quat(quat)
        return rot
    if "__tuple__" in obj:
        return tuple(_unpack(v, budget) for v in obj["__tuple__"])
    if "__dict__" in obj:
        return {str(k): _unpack(v, budget) for k, v in obj["__dict__"].items()}
    raise WireError("an object of unknown kind")


def decode(text: str):
    """The value of one line of :func:`encode`'s JSON; :class:`WireError` for anything else."""
    if len(text) > MAX_BYTES:
        raise WireError(f"a reply larger than {MAX_BYTES // 2**20} MB")
    try:
        return _unpack(json.loads(text), [MAX_BYTES])
    except WireError:
        raise
    except (ValueError, TypeError, KeyError, RecursionError) as exc:
        raise WireError(f"a malformed reply ({type(exc).__name__}: {str(exc)[:100]})") from None
