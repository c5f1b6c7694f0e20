"""A CasADi function called on numbers through preallocated buffers.

Calling a CasADi function from Python wraps every argument in a ``DM`` and
every result again: 35–45 µs a call on the sizing's functions (CasADi 3.8,
NumPy 2.4), about as long as evaluating the 16 000 instructions of the NLP's
rail-end conditions. A request of the benches' family makes about 55 such
calls. :class:`NumericFunction` copies the arguments into NumPy arrays that
CasADi reads directly (``Function.buffer()``), and reads the results from
arrays it writes: 3.7 µs of overhead on the three-argument force function,
and the same evaluation, so the same figures bit for bit.

The results are NumPy values: a 1 × 1 output is a ``float``, a column a 1-D
array, anything else a 2-D array (dense, zeros where the output's sparsity has
none). A function with one output returns that output, with several a tuple,
as CasADi does. Symbolic arguments (``SX``, ``MX``) go to the CasADi function
itself, so one object serves both a builder that calls it on symbols and the
search that calls it on numbers; every other attribute is the function's.

Not thread-safe, like the function it wraps: each thread builds its own
(:mod:`solver.per_thread`).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

_SYMBOLIC = (ca.SX, ca.MX)


class NumericFunction:
    """``function`` evaluated on floats and arrays through its own buffers (see the module's docstring)."""

    def __init__(self, function: ca.Function):
        self.function = function
        self._buffer, self._evaluate = function.buffer()
        self._inputs: list[np.ndarray] = []
        for i in range(function.n_in()):
            sparsity = function.sparsity_in(i)
            if not sparsity.is_dense():
                raise ValueError(f"{function.name()}: input {function.name_in(i)!r} is sparse; "
                                 "NumericFunction takes dense inputs only")
            values = np.zeros(sparsity.nnz())
            self._buffer.set_arg(i, memoryview(values))
            self._inputs.append(values)
        self._outputs: list[np.ndarray] = []
        self._readers = []
        for i in range(function.n_out()):
            values = np.zeros(function.nnz_out(i))
            self._buffer.set_res(i, memoryview(values))
            self._outputs.append(values)
            self._readers.append(_reader(function.sparsity_out(i)))
        self._single = function.n_out() == 1

    def __call__(self, *args):
        if len(args) != len(self._inputs):
            return self.function(*args)     # a call CasADi itself should explain
        for index, arg in enumerate(args):
            values = self._inputs[index]
            kind = type(arg)
            if kind is float or kind is int:            # the common cases first: a plain number, an array
                if values.size != 1:
                    self._wrong_size(index, 1)
                values[0] = arg
            elif kind is np.ndarray and arg.ndim <= 1:
                if arg.size != values.size:
                    self._wrong_size(index, arg.size)
                values[:] = arg
            elif isinstance(arg, _SYMBOLIC):
                return self.function(*args)
            else:                                       # a DM, a NumPy scalar or matrix, a list
                dense = np.asarray(arg.full() if isinstance(arg, ca.DM) else arg, dtype=float)
                if dense.size != values.size:
                    self._wrong_size(index, dense.size)
                values[:] = np.ravel(dense, order="F")  # CasADi's order is column-major
        self._evaluate()
        if self._single:
            return self._readers[0](self._outputs[0])
        return tuple([read(values) for read, values in zip(self._readers, self._outputs)])

    def _wrong_size(self, index: int, got: int):
        raise ValueError(f"{self.function.name()}: input {self.function.name_in(index)!r} needs "
                         f"{self._inputs[index].size} values, got {got}")

    def __getattr__(self, name: str) -> Any:
        if name == "function":      # not set yet (a copy being made): nothing to delegate to
            raise AttributeError(name)
        return getattr(self.function, name)

    def __repr__(self) -> str:
        return f"NumericFunction({self.function.name()!r})"


def _reader(sparsity: ca.Sparsity):
    """How the nonzeros of an output of ``sparsity`` become its NumPy value."""
    rows, cols = sparsity.size1(), sparsity.size2()
    if rows * cols == 1:
        return (lambda values: float(values[0])) if sparsity.nnz() else (lambda values: 0.0)
    if sparsity.is_dense():
        if cols == 1:
            return lambda values: values.copy()
        return lambda values: values.reshape((cols, rows)).T.copy()
    row_index, col_index = (np.asarray(ix, dtype=int) for ix in sparsity.get_triplet())

    def scatter(values: np.ndarray) -> np.ndarray:
        dense = np.zeros((rows, cols))
        dense[row_index, col_index] = values
        return dense[:, 0] if cols == 1 else dense

    return scatter
