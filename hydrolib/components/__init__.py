"""The component library. Importing this package fills `hydrolib.component.REGISTRY`."""
from . import sources, restrictors, valves, storage, rotary, valve43, cylinder, mechanics, signals, blocks, fluid, hose, lugre  # noqa: F401
