"""Stage 1, circuit in: the YAML file read into a checked CircuitSpec (units to SI, errors at their line)."""
