"""Stage 2, compile: the netlist compiled into one right-hand side, its Jacobian's structure and its code."""
