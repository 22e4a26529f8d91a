"""Solving an NLP: the solver registry (registry.py), compiled libraries and their cache (cache.py),
the stall watch and iteration callbacks (stall_watch.py, callback.py), recorded iterates
(history.py), BLAS thread limits (threads.py).

Nothing is imported here."""
__all__ = ['registry', 'cache', 'stall_watch', 'callback', 'history', 'threads']
