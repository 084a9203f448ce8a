"""Design optimisation (section 5): the Complex method."""
from .complex import Complex, ComplexResult  # noqa: F401
