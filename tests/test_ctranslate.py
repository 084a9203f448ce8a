"""The translator's typed subset (ctranslate.translate_integrator, in which solve/rodas.py is
written): C made from a small Python text gives what Python itself gives on it (integer counters,
/ of two integers, a[k:] tails written by a callee, integer and byte arrays, while/break/continue,
a swap), and what lies outside the subset is refused with the function and the line."""
import ctypes
import re
import shutil
import subprocess

import numpy as np
import pytest

from hydrolib.compile.ctranslate import Refused, translate_integrator

# a module's functions the typed text may call (here: one kernel, as deriv would be)
MODULE = '''
def scale(x):
    return 2.0 * x
'''

TEXT = '''
# --- template begins ---
GAIN = 3.0


def fill(out, n: "int"):
    for i in range(n):
        out[i] = scale(i) / 4      # a double's quotient of an integer
    return 0


def tally(a, n: "int", marks: "byte[]", idx: "int[]") -> "int":
    """Sums, counts and marks with every construct the integrator uses."""
    half = n / 2                   # 2.5 for n = 5 (Python's /, not C's)
    count: int = 0
    k: int = n - 1
    while k >= 0:
        if a[k] < 0.0:
            k -= 1
            continue
        if a[k] > 100.0:
            break
        marks[k] = 1
        idx[count] = k
        count += 1
        k -= 1
    tail = a[2:]
    fill(tail, n - 2)              # a callee writes the array's tail
    a[0], a[1] = a[1] + half, a[0] * GAIN
    return count
# --- Python only ---
'''


def _python(a, marks, idx):
    ns = {}
    exec(MODULE + TEXT, ns)   # noqa: S102 - the test's own text
    return ns["tally"](a, 5, marks, idx)


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_the_typed_subset_in_c_does_what_python_does_on_it(tmp_path):
    c = translate_integrator(TEXT, MODULE)
    assert "long count" in c and "unsigned char *marks" in c and "long *idx" in c and "double *tail" in c
    kernel = "static double k_scale(double x) { return 2.0 * x; }\n"
    src = tmp_path / "t.c"
    src.write_text("#include <math.h>\n" + kernel + c + "\nlong run(double *a, unsigned char *m, long *i) "
                   "{ return k_tally(a, 5, m, i); }\n")
    lib = tmp_path / "t.so"
    subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-std=c99", str(src), "-o", str(lib), "-lm"], check=True)
    run = ctypes.CDLL(str(lib)).run
    run.restype = ctypes.c_long
    a0 = np.array([1.5, -2.0, 7.0, 250.0, 4.0])
    a_py, m_py, i_py = a0.copy(), np.zeros(5, np.uint8), np.full(5, -1, np.int64)
    a_c, m_c, i_c = a0.copy(), np.zeros(5, np.uint8), np.full(5, -1, np.int64)
    n_py = _python(a_py, m_py, i_py)
    n_c = run(a_c.ctypes.data_as(ctypes.c_void_p), m_c.ctypes.data_as(ctypes.c_void_p),
              i_c.ctypes.data_as(ctypes.c_void_p))
    assert n_c == n_py == 1                 # a[4] = 4 counted, a[3] = 250 stops the loop
    assert np.array_equal(a_c, a_py) and np.array_equal(m_c, m_py) and np.array_equal(i_c, i_py)
    assert a_py[0] == -2.0 + 2.5 and a_py[2:].tolist() == [0.0, 0.5, 1.0]


@pytest.mark.parametrize("line, what", [("    x = a[0, 1]", "a Tuple expression"),        # flat arrays only
                                        ("    t = a[1:3]", "a slice other than a[k:]")])
def test_what_lies_outside_the_subset_is_refused_with_the_function_and_its_line(line, what):
    text = "# --- template begins ---\ndef f(a):\n" + line + "\n    return 0\n# --- Python only ---\n"
    with pytest.raises(Refused, match=re.escape(f"kernel 'f' to C: {what} (line 3)")):
        translate_integrator(text, "")
