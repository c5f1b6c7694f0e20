"""solver.numeric_function: buffered calls give CasADi's own figures, in the documented shapes."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from solver.numeric_function import NumericFunction


def _example() -> ca.Function:
    x, q = ca.SX.sym("x", 3), ca.SX.sym("q")
    m = ca.SX.sym("m", 2, 2)
    outputs = [
        x * q,                                                   # a dense column
        ca.jacobian(ca.vertcat(x[0] ** 2, 0, x[2]), x),          # a sparse matrix (structural zeros)
        ca.sqrt(x[0]),                                           # 1 x 1
        ca.SX(1, 1),                                             # 1 x 1 with no nonzero
        ca.SX(ca.Sparsity.triplet(3, 1, [1], [0]), x[1]),        # a sparse column
        ca.horzcat(x, 2 * x),                                    # a dense 3 x 2 matrix
        m[0, 1] - m[1, 0],                                       # reads a matrix input column-major
    ]
    return ca.Function("example", [x, q, m], outputs, ["x", "q", "m"], [f"o{i}" for i in range(len(outputs))])


def _as_documented(dm: ca.DM):
    """CasADi's DM result in the documented NumPy shape: float, 1-D column, or 2-D."""
    dense = np.array(dm)
    if dense.shape == (1, 1):
        return float(dense[0, 0])
    return dense[:, 0] if dense.shape[1] == 1 else dense


def test_results_are_closed_form_and_casadis_own_in_the_documented_shapes():
    function = _example()
    numeric = NumericFunction(function)
    x, q, m = np.array([4.0, 2.0, 3.0]), 2.0, np.array([[1.0, 5.0], [7.0, 1.0]])
    got = numeric(x, q, m)
    # Closed form first.
    assert_array_equal(got[0], [8.0, 4.0, 6.0])
    assert_array_equal(got[1], [[8.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert got[2] == 2.0 and got[3] == 0.0
    assert_array_equal(got[4], [0.0, 2.0, 0.0])
    assert_array_equal(got[5], np.column_stack([x, 2 * x]))
    assert got[6] == 5.0 - 7.0
    # Then CasADi's own call, value and type.
    for mine, theirs in zip(got, function(x, q, m)):
        expected = _as_documented(theirs)
        assert type(mine) is type(expected)
        assert_array_equal(mine, expected)
        if isinstance(mine, np.ndarray):
            assert mine.shape == expected.shape


def test_columns_dms_and_scalars_in_arrays_are_taken_as_casadi_takes_them():
    numeric = NumericFunction(_example())
    m = np.array([[1.0, 5.0], [7.0, 1.0]])
    reference = numeric(np.array([4.0, 2.0, 3.0]), 2.0, m)
    for args in ((np.array([[4.0], [2.0], [3.0]]), np.array([2.0]), m),
                 (ca.DM([4.0, 2.0, 3.0]), ca.DM(2.0), ca.DM(m))):
        for mine, expected in zip(numeric(*args), reference):
            assert_array_equal(mine, expected)


def test_a_result_is_a_copy_that_the_next_call_leaves_alone():
    numeric = NumericFunction(_example())
    m = np.eye(2)
    first = numeric(np.array([1.0, 2.0, 3.0]), 1.0, m)[0]
    numeric(np.array([9.0, 9.0, 9.0]), 1.0, m)
    assert_array_equal(first, [1.0, 2.0, 3.0])


def test_symbolic_arguments_go_to_the_casadi_function():
    numeric = NumericFunction(_example())
    y = ca.SX.sym("y", 3)
    out = numeric(y, 2.0, ca.SX.eye(2))[0]
    assert isinstance(out, ca.SX)
    assert_allclose(np.array(ca.Function("g", [y], [out])(np.array([1.0, 2.0, 3.0]))).ravel(), [2.0, 4.0, 6.0])


def test_a_wrong_size_names_the_input_and_the_sizes():
    numeric = NumericFunction(_example())
    with pytest.raises(ValueError, match=r"example: input 'x' needs 3 values, got 2"):
        numeric(np.ones(2), 1.0, np.eye(2))


def test_attributes_are_the_functions():
    function = _example()
    numeric = NumericFunction(function)
    assert numeric.name() == "example" and numeric.size1_in(0) == 3 and numeric.function is function


def test_the_simulators_launch_function_gives_casadis_figures_bit_for_bit(paper_case):
    from catalog.curves import segment_slot
    from solver.forces import pack_parameters
    from solver.integrator import END_OUTPUTS, GRID_OUTPUTS, launch_function

    launch = paper_case.launch("real", paper_case.stated_elevation_rad)
    slots = segment_slot(launch.cords.curve.segment_count)
    p = pack_parameters(launch, slots)
    numeric = launch_function(40, slots)
    assert isinstance(numeric, NumericFunction)
    for name, mine, theirs in zip(GRID_OUTPUTS + END_OUTPUTS, numeric(0.2, p), numeric.function(0.2, p)):
        assert_array_equal(np.atleast_1d(mine), np.array(theirs).ravel(), err_msg=name)


def test_the_thread_caches_size_estimate_counts_the_wrapped_function():
    """The per-thread cache's byte bound (solver.per_thread) sees through the wrapper: if it did not, objects
    holding NumericFunctions would count as empty and the cache would never drop them by size."""
    from solver.per_thread import approximate_bytes

    function = _example()
    assert approximate_bytes(NumericFunction(function)) == approximate_bytes(function) > 0
