"""Stage 5, results and reports out: result files, JSON, figures, the schematic and the FMU."""
from ..read.data import MIN_ROWS, read_data  # noqa: F401, E402  (hydrolib.results, as before the stages)
from .files import FORMATS, result_columns, write_results  # noqa: F401, E402
