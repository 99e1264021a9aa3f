"""Learning from what one step visibly changed: edges, weights, abstract pains and biases.

The learner reads only the observations: a pain that fell (``relieved``), a visible resource whose
availability rose or fell (``changed``). An observed effect creates its edge (weight
``initial_weight``) or strengthens it (``w += eta (1 - w)``). An effect the goal's known edges
made *expected* but that did not happen weakens that edge (``w -= eta_failure w``, never below
``min_weight``, so a random failure to find a resource never erases what was learned). Expected
means: the pain was above zero (relieves), the resource was visible and not full (restores), the
resource was visible (consumes). A try that changed nothing is a failed attempt to get each
visible resource the goal is known to consume (difficulty). When a goal reduced a pain -- relieved
a primitive pain, or restored a resource that has an abstract pain -- each resource it consumed
gains importance, and gets its abstract pain if it has none yet (once per resource).

What a goal needs but keeps (a tool, a place: ``requires``) never changes when the goal works,
so it is learned from the difference between a try that worked and one that did not: a visible
resource absent (availability exactly 0) at a try that changed nothing and present at the
goal's next try that worked, or present at a working try and absent at a later one that changed
nothing, creates (or strengthens) ``goal -requires-> resource``; a try that works while it is
absent weakens it (it was not needed after all). A required resource gains importance, and its
abstract pain, as a consumed one does. Availability 0 of a visible resource never occurs in
the paper's worlds (f_c = exp(-k_c / tau_c) > 0), so there nothing of this happens.
"""

from __future__ import annotations

from collections.abc import Sequence

from cogarch.agents.ml.memory import ConceptMemory, KnownEdge
from cogarch.agents.ml.motivation import Motivation
from cogarch.agents.ml.params import MLParams
from cogarch.events import Learned
from cogarch.world import Observation



def lacks_visible(obs: Observation) -> bool:
    """Whether a visible resource is absent (availability exactly 0) in ``obs``: a try then may
    have lacked a kept input. Hidden resources read 0 by construction, so only zeros beyond
    their count say so (``tuple.count`` runs in C: this is asked on every failed try)."""
    avail = obs.availability
    return avail.count(0.0) > len(avail) - len(obs.visible.resources)

class Learner:
    """Applies one transition to the memory (the graph, where every learned fact lives); the
    bias of an abstract pain is motivation's formula over the counts stored there."""

    def __init__(self, memory: ConceptMemory, motivation: Motivation, params: MLParams) -> None:
        self.memory = memory
        self.motivation = motivation
        self.params = params

    def update(
        self,
        before: Observation,
        action: int,
        after: Observation,
        *,
        visible: Sequence[bool],
        log: list[Learned] | None,
    ) -> None:
        """Learn from doing ``action`` in ``before``; ``visible`` is per resource, in ``before``."""
        mem = self.memory
        known = mem.edges[action]
        relieved, changed = after.relieved, after.changed
        if not relieved and not changed:
            if known:
                self._nothing_happened(action, known, before, visible, log)
            if lacks_visible(before):
                mem.last_failure[action] = before
                if action in mem.last_success:
                    self._missing_inputs(action, before, visible, log)
            return
        mem.last_success[action] = before.availability
        failed = mem.last_failure.pop(action, None) if mem.last_failure else None
        n = mem.n_pains
        observed: dict[int, str] = {p: "relieves" for p, _ in relieved}
        for c, delta in changed:
            observed[n + c] = "restores" if delta > 0 else "consumes"
        for edge in known:
            if edge.kind == "requires":
                if before.availability[edge.target - mem.n_pains] == 0.0:
                    self._weaken(action, edge, log)  # it worked without it
                continue
            kind = observed.get(edge.target)
            if kind == edge.kind:
                self._strengthen(action, edge, log)
            elif kind is None and self._expected(edge, before, visible):
                self._weaken(action, edge, log)
        step = before.step
        edge_to = mem.edge_to[action]
        for target, kind in observed.items():
            if target not in edge_to:
                self._new_edge(action, target, kind, step, log)
        if failed is not None:
            self._found_inputs(action, failed, before, log)
        if relieved or any(delta > 0 and mem.has_abstract(c) for c, delta in changed):
            for c, delta in changed:
                if delta < 0:
                    self._useful_use(c, step, log)
            for edge in known:
                if edge.kind == "requires" and before.availability[edge.target - n] > 0.0:
                    self._useful_use(edge.target - n, step, log)

    # -- edges --------------------------------------------------------------------------------

    def _expected(self, edge: KnownEdge, before: Observation, visible: Sequence[bool]) -> bool:
        n = self.memory.n_pains
        if edge.kind == "relieves":
            return before.pains[edge.target] > 0.0
        c = edge.target - n
        if edge.kind == "requires":  # a kept input: judged by _missing_inputs, not here
            return False
        if edge.kind == "restores":
            return visible[c] and before.availability[c] < 1.0
        return visible[c]

    def _strengthen(self, action: int, edge: KnownEdge, log: list[Learned] | None) -> None:
        weight = self.memory.strengthen(edge, self.params.eta)
        if log is not None:
            log.append(Learned("weight", self._edge_name(action, edge), "strengthened", weight))

    def _weaken(self, action: int, edge: KnownEdge, log: list[Learned] | None) -> None:
        p = self.params
        weight = self.memory.weaken(edge, p.eta_failure, p.min_weight)
        if log is not None:
            log.append(Learned("weight", self._edge_name(action, edge), "weakened", weight))

    def _new_edge(
        self, action: int, target: int, kind: str, step: int, log: list[Learned] | None
    ) -> None:
        mem = self.memory
        goal, node = mem.goal_ids[action], mem.target_ids[target]
        new_goal, new_target = goal not in mem.graph, node not in mem.graph
        edge = mem.add_goal_edge(
            action, target, kind, weight=self.params.initial_weight, step=step  # type: ignore[arg-type]
        )
        if edge is None or log is None:
            return
        if new_goal:
            log.append(Learned("node", goal, "goal"))
        if new_target:
            log.append(Learned("node", node, "resource" if target >= mem.n_pains else "pain"))
        log.append(Learned("edge", self._edge_name(action, edge), kind, edge.data["weight"]))

    def _edge_name(self, action: int, edge: KnownEdge) -> str:
        mem = self.memory
        return f"{mem.goal_ids[action]} -{edge.kind}-> {mem.target_ids[edge.target]}"

    def _nothing_happened(
        self,
        action: int,
        known: list[KnownEdge],
        before: Observation,
        visible: Sequence[bool],
        log: list[Learned] | None,
    ) -> None:
        n = self.memory.n_pains
        for edge in known:
            if self._expected(edge, before, visible):
                self._weaken(action, edge, log)
                if edge.kind == "consumes":
                    self._failed_to_get(edge.target - n, log)

    def _missing_inputs(
        self, action: int, before: Observation, visible: Sequence[bool],
        log: list[Learned] | None,
    ) -> None:
        """A try that changed nothing: each visible resource absent now and present before the
        goal's last working try is something it needs (a new ``requires`` edge, or a stronger
        one); a resource it consumes is already known as an input and left alone."""
        mem = self.memory
        n = mem.n_pains
        then = mem.last_success[action]
        now = before.availability
        edge_to = mem.edge_to[action]
        for c, f in enumerate(now):
            if f != 0.0 or then[c] <= 0.0 or not visible[c]:
                continue
            edge = edge_to.get(n + c)
            if edge is None:
                self._new_edge(action, n + c, "requires", before.step, log)
            elif edge.kind == "requires":
                self._strengthen(action, edge, log)

    def _found_inputs(
        self, action: int, failed: Observation, before: Observation, log: list[Learned] | None
    ) -> None:
        """A try that worked after one that did not: each resource visible and absent then,
        present now, that the goal has no edge to yet, is something it needs (``requires``)."""
        mem = self.memory
        n = mem.n_pains
        edge_to = mem.edge_to[action]
        then, now = failed.availability, before.availability
        for c in sorted(failed.visible.resources):
            if then[c] == 0.0 and now[c] > 0.0 and n + c not in edge_to:
                self._new_edge(action, n + c, "requires", before.step, log)

    # -- abstract pains -------------------------------------------------------------------------

    def _useful_use(self, c: int, step: int, log: list[Learned] | None) -> None:
        """A use of ``c`` that reduced a pain: one more importance (the abstract pain first)."""
        mem = self.memory
        if not mem.has_abstract(c):
            mem.add_abstract(c, step=step, importance=0, difficulty=mem.early_difficulty[c])
            if log is not None:
                log.append(Learned("abstract_pain", mem.abstract_ids[c],
                                   "lack of " + mem.target_ids[mem.n_pains + c].partition(":")[2]))
        importance, difficulty = mem.abstract_counts(c)
        self._set_bias(c, importance + 1, difficulty, log)

    def _failed_to_get(self, c: int, log: list[Learned] | None) -> None:
        """A failed attempt to get ``c``: one more difficulty (kept aside until the node exists)."""
        mem = self.memory
        if not mem.has_abstract(c):
            mem.count_early_failure(c)
            return
        importance, difficulty = mem.abstract_counts(c)
        self._set_bias(c, importance, difficulty + 1, log)

    def _set_bias(
        self, c: int, importance: int, difficulty: int, log: list[Learned] | None
    ) -> None:
        """Store the counts and the bias motivation derives from them on the abstract pain."""
        bias = self.motivation.bias_of(importance, difficulty)
        changed = self.memory.set_abstract(
            c, bias=bias, importance=importance, difficulty=difficulty
        )
        if log is not None and changed:  # a saturated bias is not news
            log.append(Learned("bias", self.memory.abstract_ids[c], "", bias))
