"""Examples users can copy: ``examples.reliever`` is an agent of one's own (docs/agents.md)."""
