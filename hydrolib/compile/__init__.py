"""Stage 2, compile: the netlist compiled into one right-hand side, its Jacobian's structure and its code."""

import threading

# CPython's ast module is not safe to use from two threads at once ("AST constructor recursion
# depth mismatch", seen with calibration's candidate fits on a Dask worker's threads): the
# compiler, the Jacobian's generator and the C translator take this lock while they read or make
# syntax trees. Compiling is milliseconds; the runs in parallel are what takes the time.
SYNTAX = threading.RLock()
