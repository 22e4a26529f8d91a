"""Independent checks of a result: Pinocchio statics of postures and motion knots (statics.py),
the motion's inertial loads against its contacts (dynamics.py).

Nothing is imported here."""
__all__ = ['statics', 'dynamics']
