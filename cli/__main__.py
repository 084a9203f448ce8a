"""`python -m cli` is `hydro` (used by tests that must kill a real process)."""
from .main import main

main()
