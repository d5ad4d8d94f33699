"""Evaluate a CasADi Function on NumPy arrays without copies (``Function.buffer``).

CasADi stores matrices column-major, so an (n, k) C-ordered NumPy array is
the (k, n) matrix a mapped Function expects: batches are rows.
"""

import numpy as np

__all__ = ["evaluate"]


def evaluate(fn, args, output_shapes):
    """Call ``fn`` on ``args`` writing into freshly allocated outputs, without copying.

    Parameters
    ----------
    fn : casadi.Function
        The Function to call (mapped Functions included).
    args : sequence of array_like
        One per input, each with as many numbers as the input has.
    output_shapes : sequence of tuple
        NumPy shapes of the outputs (as many numbers as each output has).

    Returns
    -------
    list of numpy.ndarray
        One float array per output, of the shapes asked for, filled by ``fn``.

    Raises
    ------
    ValueError
        If an input does not have as many numbers as ``fn`` expects.
    """
    inputs = [np.ascontiguousarray(a, dtype=float) for a in args]
    for k, (a, n) in enumerate(zip(inputs, (fn.nnz_in(i) for i in range(fn.n_in())))):
        if a.size != n:
            raise ValueError(f"input {fn.name_in(k)!r} of {fn.name()} needs {n} numbers, got {a.size}")
    outputs = [np.empty(shape) for shape in output_shapes]
    buf, trigger = fn.buffer()
    for i, a in enumerate(inputs):
        buf.set_arg(i, memoryview(a))
    for i, o in enumerate(outputs):
        buf.set_res(i, memoryview(o))
    trigger()
    return outputs
