"""Agents of one's own that break the protocol, for tests/test_agent_contract.py (issue 25,
finding F17)."""
