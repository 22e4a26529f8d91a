"""What the robot climbs: the environment (floor, boxes, contact surfaces; environment.py) and
the contact stages' specs (contacts.py).

Nothing is imported here."""
__all__ = ['environment', 'contacts']
