"""Raises KeyboardInterrupt while being imported (F17)."""

raise KeyboardInterrupt
