"""A safe wire format for the values a graded function takes and returns: JSON, never pickle.

The grader sends a student's function its arguments and reads back what it returned across a
process boundary, from a process it does not trust. Only plain values cross: ``None``, bools,
numbers, strings, lists, tuples, string-keyed dicts, numeric NumPy arrays (dtype, shape and
bytes) and scipy ``Rotation`` objects (as scalar-last quaternions). A long list of alike tuples (a
filter's steps: a rotation, an array, a float each) crosses as one array per position. :func:`decode` builds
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
#: Bytes charged to the budget for each object built (an array, a row), whatever its data: a reply of many empty
#: arrays is as bounded as one of a few large ones.
OBJECT_COST = 256
#: The shortest list of alike tuples sent as columns (:func:`_pack_rows`).
ROWS = 16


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
        rows = _pack_rows(value)
        return rows if rows is not None else [_pack(v) for v in value]
    if isinstance(value, dict) and all(isinstance(k, str) for k in value):
        return {"__dict__": {k: _pack(v) for k, v in value.items()}}
    raise WireError(f"a {type(value).__name__} (return a NumPy array, a number or a scipy Rotation)")


def _column_kind(column: list) -> str | None:
    from scipy.spatial.transform import Rotation

    first = column[0]
    if isinstance(first, Rotation) and all(isinstance(v, Rotation) and v.single for v in column):
        return "rot"
    if isinstance(first, np.ndarray) and first.dtype.kind in _KINDS and all(
            isinstance(v, np.ndarray) and v.dtype == first.dtype and v.shape == first.shape for v in column):
        return "nd"
    if all(type(v) is float or isinstance(v, np.floating) for v in column):
        return "float"
    return None


def _pack_rows(value: list):
    """A list of at least :data:`ROWS` tuples of the same length, each position all rotations, all arrays of one
    dtype and shape, or all floats, as one array per position; None for any other list."""
    if len(value) < ROWS or not all(type(v) is tuple and len(v) == len(value[0]) for v in value):
        return None
    columns = list(zip(*value, strict=True))
    kinds = [_column_kind(list(c)) for c in columns]
    if not columns or None in kinds:
        return None
    packed = [np.array([r.as_quat() for r in c]) if kind == "rot" else np.stack(c) if kind == "nd" else
              np.array(c, dtype=float) for c, kind in zip(columns, kinds, strict=True)]
    return {"__rows__": [{kind: _pack(arr)} for kind, arr in zip(kinds, packed, strict=True)], "n": len(value)}


def encode(value) -> str:
    """One line of JSON for ``value`` (a plain value as the module says); :class:`WireError` otherwise."""
    return json.dumps(_pack(value), separators=(",", ":"))


def _unpack(obj, budget: list):
    from scipy.spatial.transform import Rotation

    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    budget[0] -= OBJECT_COST // 8
    if budget[0] < 0:
        raise WireError(f"a reply larger than {MAX_BYTES // 2**20} MB")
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
        budget[0] -= len(data) + OBJECT_COST  # an empty array costs memory too
        if budget[0] < 0:
            raise WireError(f"a reply larger than {MAX_BYTES // 2**20} MB")
        return np.frombuffer(data, dtype=dtype).reshape(shape).copy()
    if "__rot__" in obj:
        quat = np.asarray(_unpack(obj["__rot__"], budget), dtype=float)
        rot = Rotation.from_quat(quat)
        return rot
    if "__tuple__" in obj:
        return tuple(_unpack(v, budget) for v in obj["__tuple__"])
    if "__rows__" in obj:
        return _unpack_rows(obj, budget)
    if "__dict__" in obj:
        return {str(k): _unpack(v, budget) for k, v in obj["__dict__"].items()}
    raise WireError("an object of unknown kind")


def _unpack_rows(obj: dict, budget: list) -> list:
    from scipy.spatial.transform import Rotation

    n, columns = int(obj["n"]), []
    budget[0] -= n * OBJECT_COST * max(1, len(obj["__rows__"]))  # the rows to build, before building them
    if n < 0 or budget[0] < 0:
        raise WireError(f"a reply larger than {MAX_BYTES // 2**20} MB (its {n} rows)")
    for column in obj["__rows__"]:
        if not isinstance(column, dict) or len(column) != 1:
            raise WireError("a malformed column of rows")
        (kind, packed), = column.items()
        arr = _unpack(packed, budget)
        if not isinstance(arr, np.ndarray) or arr.ndim < 1 or len(arr) != n or kind not in ("rot", "nd", "float") \
                or (kind == "rot" and arr.shape != (n, 4)) or (kind == "float" and arr.shape != (n,)):
            raise WireError("a malformed column of rows")
        columns.append([Rotation.from_quat(q) for q in arr] if kind == "rot" else
                       arr.tolist() if kind == "float" else [row.copy() for row in arr])
    return [tuple(row) for row in zip(*columns, strict=True)] if columns else []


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
