"""The kernels' language as a contract: a construct whose C meaning differs from Python's is refused
where the kernel is registered (its name and line) and by the translator; a circuit that cannot
take the C fast path says so once, with the reason."""
import math
import warnings

import pytest

from hydrolib import kernel_subset
from hydrolib.compile import csolver
from hydrolib.compile.ctranslate import Refused, translate_functions
from hydrolib.component import Component, register
from hydrolib.errors import HydroWarning
from hydrolib.kernel_subset import KernelRefused


def wraps_phase(x, p):
    return x % p                      # Python: (-1) % 3 == 2.0; C's fmod: -1.0


def first_set(a, b):
    return a or b                     # Python: 0.5 or 2.0 == 0.5; C's ||: 1.0


def halves(n):
    return n // 2


def inside(lo, x, hi):
    return 1.0 if lo < x < hi else 0.0


def clipped_test(a, b, x):
    if (a > 0.0 and x > b) or not (x < a or x < b):   # and/or as tests mean the same in C: kept
        return 1.0
    return 0.5 if a > 1.0 or b > 1.0 else 0.0


def test_the_meanings_python_and_c_differ_on_are_what_is_refused():
    assert wraps_phase(-1.0, 3.0) == 2.0 and math.fmod(-1.0, 3.0) == -1.0
    assert first_set(0.5, 2.0) == 0.5


@pytest.mark.parametrize("kernel, says", [(wraps_phase, "a % b"), (first_set, "`and`/`or` as a value"),
                                          (halves, "a // b"), (inside, "a chained comparison")])
def test_a_kernel_with_a_changed_meaning_is_refused_at_registration_with_its_name_and_line(kernel, says):
    class Bad(Component):
        type = f"bad_{kernel.__name__}"
        kernels = (kernel,)
    with pytest.raises(KernelRefused) as err:
        register(Bad)
    line = kernel.__code__.co_firstlineno + 1
    assert f"kernel '{kernel.__name__}'" in str(err.value) and f"test_kernel_subset.py:{line}" in str(err.value)
    assert says in str(err.value)
    with pytest.raises(Refused, match=kernel.__name__):     # and the translator refuses it too
        translate_functions([kernel])


def test_and_or_as_a_test_is_kept():
    kernel_subset.check(clipped_test)
    c = translate_functions([clipped_test])
    assert "clipped_test(" in c and "||" in c and "&&" in c


def test_every_registered_kernel_keeps_the_contract():
    import hydrolib.components  # noqa: F401  (registers every type)
    from hydrolib.component import REGISTRY
    kernels = {k for cls in REGISTRY.values() for k in cls.kernels}
    assert len(kernels) > 40
    for k in kernels:
        kernel_subset.check(k)


def test_a_circuit_off_the_fast_path_says_so_once_with_the_reason(monkeypatch):
    def refuse(*_):
        raise Refused("cannot export kernel 'k' to C: a loop over a tuple (line 3)")
    monkeypatch.setattr(csolver, "c_source", refuse)
    monkeypatch.setattr(csolver, "build", lambda make, cc, key: make())
    monkeypatch.setattr(csolver, "compiler", lambda: "cc")
    monkeypatch.setattr(csolver, "_SAID", set())
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        assert csolver.load("src", 1, 0) is None and csolver.load("src", 1, 0) is None
    said = [str(w.message) for w in seen if issubclass(w.category, HydroWarning)]
    assert len(said) == 1 and "loop over a tuple" in said[0] and "numba" in said[0]
