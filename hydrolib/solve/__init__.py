"""Stage 3, solve: RODAS4 on the compiled right-hand side (C or numba), one run or a batch."""
