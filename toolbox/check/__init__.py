"""Independent checks of a result: Pinocchio statics of postures and motion knots (statics.py).

Nothing is imported here."""
__all__ = ['statics']
