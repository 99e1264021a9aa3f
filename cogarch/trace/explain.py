"""Why a step's choice was made, in words the trace prints under the pains.

The agents report what they decided (the reason, the winning pain, the pains with their
thresholds); this module turns that into one sentence per step, so a reader never has to know
the agents' rules to follow a trace:

- ``planned``: the winner is the strongest pain at or above its own threshold (an abstract pain
  has the agent's ``abstract_threshold``, a primitive pain the scenario's threshold);
- ``bored``: no pain reaches its threshold and curiosity is bored (its last passes over the
  visible pairs taught nothing new), so the ML agent serves its strongest primitive pain anyway;
  the event says ``planned`` or ``exploring``, the winner below its threshold says ``bored``;
- ``curious``: no pain reaches its threshold, so the ML agent tries pairs to learn what they do;
- ``exploring``: the winner has no known goal that serves it, so a pair is tried for it;
- ``exploit`` / ``explore``: an RL learner's greedy action (highest Q) or its epsilon-random one;
  for a policy-gradient learner (``ppo``), a draw from its policy that was or was not the
  policy's most probable visible pair;
- ``oracle``: the plan through the true rules for the strongest pain that has one;
- ``random``: a uniformly random visible pair.
"""

from __future__ import annotations

from cogarch.events import PainReading, StepEvent

#: What each kind of choice means, as the trace and the docs say it.
MEANING = {
    "planned": "serves the strongest pain at or above its threshold through a learned plan",
    "bored": (
        "no pain is at its threshold and curiosity is bored (its last passes taught nothing), "
        "so it serves its strongest primitive pain"
    ),
    "curious": "no pain is at its threshold, so it tries pairs to learn what they do",
    "exploring": "no learned goal serves the winner yet, so it tries a pair for it",
    "exploit": "the action it rates best so far (an RL learner: the highest Q value)",
    "explore": "a random action instead of its best (an RL learner: epsilon-greedy)",
    "oracle": "the plan through the true rules for the strongest pain that has one",
    "random": "a uniformly random visible pair",
}
#: Agents whose explore / exploit mean something else: PPO samples its action from its policy.
AGENT_MEANING = {
    "ppo": {
        "exploit": "a draw from its policy that was the policy's most probable visible pair",
        "explore": "a draw from its policy that was not its most probable visible pair",
    },
}


def meaning(kind: str, agent: str = "") -> str:
    """What a kind of choice means for this agent (its own wording, else the shared one)."""
    return AGENT_MEANING.get(agent.split("@")[0], {}).get(kind, MEANING.get(kind, ""))


def _reading(event: StepEvent, name: str | None) -> PainReading | None:
    return next((p for p in event.pains if p.name == name), None)


def below_threshold(p: PainReading) -> bool:
    """A pain under its own threshold (False when the threshold is not known)."""
    return p.threshold is not None and p.value < p.threshold


def motive(event: StepEvent) -> str:
    """The kind of choice: the event's reason, or ``bored`` for an ML winner below threshold."""
    if event.reason in ("planned", "exploring"):
        won = _reading(event, event.winner)
        if won is not None and below_threshold(won):
            return "bored"
    return event.reason


def compare_text(p: PainReading) -> str:
    """``0.45 ≥ 0.40`` or ``0.3996 < 0.40``: a pain against its threshold, never a rounded tie
    that reads the wrong way."""
    if p.threshold is None:
        return f"{p.value:.2f}"
    sign = "<" if p.value < p.threshold else "≥"
    digits = 2
    while digits < 6 and f"{p.value:.{digits}f}" == f"{p.threshold:.{digits}f}" and (
        p.value != p.threshold
    ):
        digits += 1
    return f"{p.value:.{digits}f} {sign} {p.threshold:.2f}"


def why(event: StepEvent) -> str:
    """One sentence: why this step's action was chosen (empty when there is nothing to add)."""
    kind = motive(event)
    won = _reading(event, event.winner)
    name = _label(event.winner) if event.winner else ""
    if kind == "planned" and won is not None and won.threshold is not None:
        at = [p for p in event.pains if not below_threshold(p)]
        rivals = "the only pain at its threshold" if len(at) <= 1 else (
            f"the strongest of {len(at)} pains at their thresholds")
        return f"planned: {name} {compare_text(won)} is {rivals}"
    if kind == "bored":
        return f"bored: {MEANING['bored']}, {name}"
    if kind == "exploring" and name:
        return f"exploring: no learned goal serves {name} yet, so it tries a pair for it"
    if kind in MEANING:
        return f"{kind}: {meaning(kind, event.agent)}"
    return ""


def _label(node: str | None) -> str:
    from cogarch.trace.render import short

    return short(node or "")
