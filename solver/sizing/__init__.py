"""Sizing core: pick cord type, count, length and roller setting (brief section 6)."""

from solver.sizing.problem import (ConstraintMargin, DesignCandidate, DesignChoice, DesignOutcome, DesignProblem,
                                   Diagnosis, Objective, Requirements, SolverStats)
from solver.sizing.search import VERIFY_RTOL, VERIFY_STRAIN_TOL, size_catapult

__all__ = [
    "ConstraintMargin", "DesignCandidate", "DesignChoice", "DesignOutcome", "DesignProblem", "Diagnosis",
    "Objective", "Requirements", "SolverStats", "VERIFY_RTOL", "VERIFY_STRAIN_TOL", "size_catapult",
]
