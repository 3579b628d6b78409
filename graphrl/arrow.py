"""Arrow tables from numpy columns without importing pandas.

`pa.array` and `pa.table` of numpy arrays or Python lists ask pyarrow's pandas shim whether
the input is a pandas object, and that imports pandas: about 0.65 s of every run's
start-up, for a run that writes only numbers and a few strings. Building the arrays from
their buffers skips that check. The values are the same: Arrow stores a float64, int64,
bool or string column exactly as these buffers hold it. Anything else (other dtypes, a
None) goes through `pa.array` as before.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import pyarrow as pa

_NUMERIC = {pa.float64(): np.float64, pa.int64(): np.int64}


def column(values: Any, type: pa.DataType | None = None) -> pa.Array:
    """`values` (a numpy array or a sequence) as an Arrow array of `type` (by default the
    type of the numpy dtype)."""
    if type is None:
        arr = np.asarray(values)
        type = {np.dtype(np.float64): pa.float64(), np.dtype(np.int64): pa.int64(),
                np.dtype(bool): pa.bool_()}.get(arr.dtype)
        if type is None:
            return pa.array(values)
    if type in _NUMERIC:
        if isinstance(values, np.ndarray) or not any(v is None for v in values):
            arr = np.ascontiguousarray(values, dtype=_NUMERIC[type])
            return pa.Array.from_buffers(type, len(arr), [None, pa.py_buffer(arr)])
    elif type == pa.bool_():
        if isinstance(values, np.ndarray) or not any(v is None for v in values):
            arr = np.asarray(values, dtype=bool)
            bits = np.packbits(arr, bitorder="little")  # Arrow's validity-style bit order
            return pa.Array.from_buffers(type, len(arr), [None, pa.py_buffer(bits)])
    elif type == pa.string():
        if all(isinstance(v, str) for v in values):
            data = [v.encode() for v in values]
            offsets = np.zeros(len(data) + 1, dtype=np.int32)
            np.cumsum([len(d) for d in data], out=offsets[1:])
            return pa.Array.from_buffers(type, len(data), [None, pa.py_buffer(offsets),
                                                           pa.py_buffer(b"".join(data))])
    return pa.array(values, type=type)


def table(columns: Mapping[str, Any]) -> pa.Table:
    """`pa.table(columns)` for a dict of numpy columns."""
    return pa.table({name: column(values) for name, values in columns.items()})


def table_from_rows(rows: Iterable[Mapping[str, Any]], schema: pa.Schema) -> pa.Table:
    """`pa.Table.from_pylist(rows, schema=schema)`: missing keys are nulls."""
    rows = list(rows)
    arrays: list[pa.Array] = []
    for f in schema:
        values: Sequence[Any] = [r.get(f.name) for r in rows]
        arrays.append(column(values, f.type))
    return pa.Table.from_arrays(arrays, schema=schema)


def values(col: pa.ChunkedArray | pa.Array) -> np.ndarray:
    """A float64, int64 or bool column without nulls as a (writable) numpy array, read from
    its buffers: `to_numpy` imports pandas too."""
    arr = col.combine_chunks() if isinstance(col, pa.ChunkedArray) else col
    if arr.null_count == 0:
        if arr.type in _NUMERIC:
            dtype = np.dtype(_NUMERIC[arr.type])
            return np.frombuffer(arr.buffers()[1], dtype=dtype, count=len(arr),
                                 offset=arr.offset * dtype.itemsize).copy()
        if arr.type == pa.bool_():
            bits = np.unpackbits(np.frombuffer(arr.buffers()[1], dtype=np.uint8),
                                 bitorder="little")
            return bits[arr.offset:arr.offset + len(arr)].astype(bool)
    return arr.to_numpy(zero_copy_only=False)
