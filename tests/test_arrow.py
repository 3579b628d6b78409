"""graphrl.arrow builds the same Arrow arrays as pyarrow's own constructors."""

import numpy as np
import pyarrow as pa
import pytest

from graphrl import arrow


@pytest.mark.parametrize("values", [np.array([0.5, -1.0, np.nan, np.inf]),
                                    np.arange(-3, 7, dtype=np.int64),
                                    np.array([True, False, True, True, False, False, True,
                                              False, True]),
                                    np.zeros(0)])
def test_columns_equal_pyarrow_and_read_back(values):
    got = arrow.column(values)
    want = pa.array(values)
    assert got.type == want.type and got.null_count == 0
    np.testing.assert_array_equal(np.array(got.to_pylist()), np.array(want.to_pylist()))
    back = arrow.values(pa.chunked_array([got[:2], got[2:]]))  # several chunks, offsets
    np.testing.assert_array_equal(back, values)
    assert back.dtype == values.dtype and back.flags.writeable


def test_rows_equal_from_pylist():
    schema = pa.schema([("task", pa.string()), ("seed", pa.int64()),
                        ("ret", pa.float64()), ("ok", pa.bool_())])
    rows = [{"task": "puddle", "seed": 0, "ret": -1.25, "ok": True},
            {"task": "äрм", "seed": 3, "ret": 2.0, "ok": False},
            {"task": "x", "seed": 4, "ok": True}]  # a missing value is a null
    got = arrow.table_from_rows(rows, schema)
    assert got.equals(pa.Table.from_pylist(rows, schema=schema))
    assert got.schema.equals(schema)
