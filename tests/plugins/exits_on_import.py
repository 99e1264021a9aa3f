"""Exits while being imported (F17)."""

import sys

sys.exit(7)
