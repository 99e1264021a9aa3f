"""Agents of one's own that break the protocol, for tests/test_attack_fixes.py (F17)."""
