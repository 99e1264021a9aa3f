"""Context probes (``explore: context``): curious tries that put a pair where its effect can show.

The learning rules of :mod:`.learning` can only learn an effect in a context where it shows: a
restorer restores nothing while its resource is full, and a consumer creates an abstract pain only
when its use reduced a pain (it relieved one, or restored a resource that has an abstract pain
and was below full). Passes over the visible pairs in random order meet those contexts by chance,
and in a chain the chance shrinks with depth: that is what makes the paper's curiosity slow in
large worlds. The probes read the agent's own graph (never the rules) for *gaps* it can name, and
for each gap make the one try that can close it, or the one try that opens its context first:

- **abstract gap**: a resource without an abstract pain whose known consumer is known to reduce a
  pain (relieves p, or restores c' that has an abstract pain). Try that consumer while p > 0 or
  c' is below full; with c' full, first try a known consumer of c' (it uses a unit of c').
- **consumer gap**: a resource introduced by a later stage that no known goal consumes yet. Old
  pairs may behave differently now: try the goals already known to do something, most recently
  learned first (what appeared last is the likeliest to touch what appears now), once each.
- **restorer gap**: a visible resource that no known goal restores and that is full, so that no
  try can show its restorer. Try a known consumer of it once: the passes then test every pair
  against it while it stays below full.

Probes are bounded: a gap's probe is made at most :data:`TRIES` times until the agent learns
something new (its count of facts grows), and a consumer gap tries each known goal once. They
run only when curiosity would (no pain wins): the motivation layer decides *whether* to be
curious, the probes and the passes of :mod:`.explore` decide *what* to try. No random draw is
made here: the probes are a function of the graph, the stage and the observation.
"""

from __future__ import annotations

from collections.abc import Sequence

from cogarch.agents.ml.memory import ConceptMemory

#: Probes for one gap before it is shelved until the agent learns something new.
TRIES = 3
_ABSTRACT, _CONSUMER, _RESTORER = range(3)


class ContextProbes:
    """The gaps of the agent's graph and the next try that closes one, or opens its context."""

    def __init__(self, memory: ConceptMemory) -> None:
        self._mem = memory
        self._n = memory.n_pains
        self._facts = -1
        self._stage: object = None
        self._visible: list[int] = []  # visible resources, ascending
        # Rebuilt from the graph when its facts or the stage change:
        self._consumers: dict[int, list[int]] = {}  # resource -> goals known to consume it
        #: Per goal known to consume a resource without an abstract pain: what it is known to
        #: reduce (pain i, or n + c' for a resource c' with an abstract pain).
        self._reduces: dict[int, list[int]] = {}
        #: Visible resources that no known goal restores and some known goal consumes.
        self._unrestored: list[int] = []
        # Probes made per gap (kind, resource) since the facts last grew.
        self._made: dict[tuple[int, int], int] = {}
        # Consumer gaps: resource -> the known goals still to try, popped newest first.
        self._searching: dict[int, list[int]] = {}
        #: (facts, stage, availability) at which the last scan found no probe.
        self._idle_at: tuple[int, object, object] | None = None

    def on_stage(self, *, stage: object, visible: Sequence[int], introduced: Sequence[int]) -> None:
        """A new stage: ``visible`` resources now, ``introduced`` the ones new in it."""
        self._stage = stage
        self._visible = sorted(visible)
        self._facts = -1  # the gaps are over the visible resources: rebuild them
        if not self._mem.edges:  # nothing known to try again (the first stage)
            return
        known = list(self._mem.edges)  # goals with an effect, popped newest learned first
        for c in introduced:
            self._searching[c] = list(known)

    def next(
        self,
        *,
        pains: Sequence[float],
        availability: Sequence[float],
        can_do: Sequence[bool],
    ) -> int | None:
        """The probe to make now (an action id), or None: then the passes choose."""
        mem = self._mem
        if mem.facts != self._facts:
            self._rebuild()
        key = (self._facts, self._stage, availability)
        if self._idle_at is not None and self._idle_at[0] == key[0] and (
            self._idle_at[1] is key[1] and self._idle_at[2] is key[2]
        ):
            return self._pain_probe(pains, can_do)
        action = self._pain_probe(pains, can_do)
        if action is None:
            action = self._resource_probe(availability, can_do)
        if action is None:
            self._idle_at = key
        return action

    # -- the gaps ---------------------------------------------------------------------------------

    def _rebuild(self) -> None:
        mem, n = self._mem, self._n
        self._facts = mem.facts
        self._made.clear()
        self._idle_at = None
        consumers: dict[int, list[int]] = {}
        restored: set[int] = set()
        reduces: dict[int, list[int]] = {}
        for goal, edges in mem.edges.items():
            uses = [e.target - n for e in edges if e.kind == "consumes"]
            for c in uses:
                consumers.setdefault(c, []).append(goal)
            targets = []
            for e in edges:
                if e.kind == "relieves":
                    targets.append(e.target)
                elif e.kind == "restores":
                    restored.add(e.target - n)
                    if mem.has_abstract(e.target - n):
                        targets.append(e.target)
            if targets and any(not mem.has_abstract(c) for c in uses):
                reduces[goal] = targets
        self._consumers, self._reduces = consumers, reduces
        self._unrestored = [c for c in self._visible if c not in restored and c in consumers]
        for c in [c for c in self._searching if c in consumers]:
            del self._searching[c]  # its consumer is known now

    def _allowed(self, kind: int, c: int) -> bool:
        return self._made.get((kind, c), 0) < TRIES

    def _made_one(self, kind: int, c: int, action: int) -> int:
        self._made[kind, c] = self._made.get((kind, c), 0) + 1
        return action

    def _pain_probe(self, pains: Sequence[float], can_do: Sequence[bool]) -> int | None:
        """An abstract gap closed by relieving a primitive pain (few: one per pain at most)."""
        mem, n = self._mem, self._n
        for goal, targets in self._reduces.items():
            if not can_do[goal]:
                continue
            for t in targets:
                if t < n and pains[t] > 0.0:
                    for c in mem.index.consumes[goal]:
                        if not mem.has_abstract(c) and self._allowed(_ABSTRACT, c):
                            return self._made_one(_ABSTRACT, c, goal)
        return None

    def _resource_probe(
        self, availability: Sequence[float], can_do: Sequence[bool]
    ) -> int | None:
        mem, n = self._mem, self._n
        consumers = self._consumers
        # Abstract gaps served through a resource c' with an abstract pain.
        for goal, targets in self._reduces.items():
            if not can_do[goal]:
                continue
            for c in mem.index.consumes[goal]:
                if mem.has_abstract(c) or not self._allowed(_ABSTRACT, c):
                    continue
                for t in targets:
                    if t < n:
                        continue
                    used = t - n
                    if availability[used] < 1.0:
                        return self._made_one(_ABSTRACT, c, goal)
                    opener = self._doable(consumers.get(used, ()), can_do, other_than=goal)
                    if opener is not None:
                        return self._made_one(_ABSTRACT, c, opener)
        # Consumer gaps: a resource a later stage introduced, no known consumer yet.
        for left in self._searching.values():
            while left:
                goal = left.pop()
                if can_do[goal]:
                    return goal
        self._searching = {c: left for c, left in self._searching.items() if left}
        # Restorer gaps: a full visible resource nothing known restores.
        for c in self._unrestored:
            if availability[c] < 1.0 or not self._allowed(_RESTORER, c):
                continue
            opener = self._doable(consumers.get(c, ()), can_do)
            if opener is not None:
                return self._made_one(_RESTORER, c, opener)
        return None

    @staticmethod
    def _doable(
        goals: Sequence[int], can_do: Sequence[bool], other_than: int = -1
    ) -> int | None:
        for g in goals:
            if g != other_than and can_do[g]:
                return g
        return None
