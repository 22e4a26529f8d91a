"""Motion between stances: segments with fixed contact sets (segments.py), each a multi-knot NLP
built from the stage terms (problem.py, terms.py), solved in order and time-scaled (planner.py),
sampled into plan.json's ``motion`` block (sampling.py). Nothing is imported here."""
__all__ = ["segments", "terms", "problem", "planner", "sampling"]
