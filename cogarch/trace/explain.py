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

Where the agent weighed alternatives the sentence names them with their scores: the ML agent's
goals that could serve the winner (``StepEvent.alternatives``, weight x availability), an RL
learner's top actions (``StepEvent.q_values``; PPO's are policy probabilities). An agent that
gives no Q values is not explained in RL words, and one that sets ``StepEvent.why`` (a
plug-in) is explained in its own sentence.
"""

from __future__ import annotations

from cogarch.events import MAX_WHY, PainReading, StepEvent
from cogarch.text import clip, escape_controls

#: Alternatives a why line names (the chosen one included); the rest are counted.
TOP_ALTERNATIVES = 3

#: What each kind of choice means, as the trace and the docs say it.
MEANING = {
    "planned": "serves the strongest pain at or above its threshold through a learned plan",
    "bored": (
        "no pain is at its threshold and curiosity is bored (its last passes taught nothing), "
        "so it serves its strongest primitive pain"
    ),
    "curious": "no pain is at its threshold, so it tries pairs to learn what they do",
    "exploring": "no learned goal serves the winner yet, so it tries a pair for it",
    "exploit": "the action it rates best so far",
    "explore": "a random action instead of its best",
    "oracle": "the plan through the true rules for the strongest pain that has one",
    "random": "a uniformly random visible pair",
}
#: What explore / exploit mean for an agent that gave Q values (an RL learner).
Q_MEANING = {
    "exploit": "the highest Q value of the visible pairs",
    "explore": "a random action instead of its best (epsilon-greedy)",
}
#: Agents whose explore / exploit mean something else: PPO samples its action from its policy.
AGENT_MEANING = {
    "ppo": {
        "exploit": "a draw from its policy that was the policy's most probable visible pair",
        "explore": "a draw from its policy that was not its most probable visible pair",
    },
}


def meaning(kind: str, agent: str = "", *, q_values: bool = False) -> str:
    """What a kind of choice means for this agent (its own wording, else the shared one);
    ``q_values``: the agent gave Q values, so explore / exploit are an RL learner's."""
    own = AGENT_MEANING.get(agent.split("@")[0], {}).get(kind)
    if own is not None:
        return own
    if q_values and kind in Q_MEANING:
        return Q_MEANING[kind]
    return MEANING.get(kind, "")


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
    if event.why:
        return f"{kind}: {escape_controls(clip(' '.join(event.why.split()), MAX_WHY))}"
    won = _reading(event, event.winner)
    name = _label(event.winner) if event.winner else ""
    weighed = _weighed(event)
    if kind == "planned" and won is not None and won.threshold is not None:
        at = [p for p in event.pains if not below_threshold(p)]
        rivals = "the only pain at its threshold" if len(at) <= 1 else (
            f"the strongest of {len(at)} pains at their thresholds")
        return f"planned: {name} {compare_text(won)} is {rivals}{weighed}"
    if kind == "bored":
        return f"bored: {MEANING['bored']}, {name}{weighed}"
    if kind == "exploring" and name:
        return f"exploring: no learned goal serves {name} yet, so it tries a pair for it"
    if kind in ("exploit", "explore") and event.q_values:
        return f"{kind}: {meaning(kind, event.agent, q_values=True)}{_top_actions(event, kind)}"
    if kind in MEANING:
        return f"{kind}: {meaning(kind, event.agent)}"
    return ""


def _weighed(event: StepEvent) -> str:
    """``; it weighed the goals serving it (...): A 0.810, ahead of B 0.400`` (ML's choice
    between goals), or nothing when there was no alternative."""
    if len(event.alternatives) < 2:
        return ""
    return (
        "; it weighed the goals serving it (weight × availability): "
        + _ranked(event.alternatives)
    )


def _top_actions(event: StepEvent, kind: str) -> str:
    """The top actions and their values: ``: A 0.812, ahead of B 0.640 and C 0.133`` when it
    exploited, ``; its best was A (0.812)`` when it explored."""
    values = event.q_values
    if kind == "exploit":
        chosen = next((q for a, q in values if a == event.action), None)
        if chosen is not None and chosen >= values[0][1]:  # a tie broken its way: it goes first
            values = ((event.action, chosen), *((a, q) for a, q in values if a != event.action))
        return f": {_ranked(values)}"
    best, value = values[0]
    if event.agent.split("@")[0] == "ppo":  # its values are the policy's probabilities
        return f"; its most probable was {_label(best)} (p={value:.3f})"
    return f"; its best was {_label(best)} ({value:.3f})"


def _ranked(values: tuple[tuple[str, float], ...]) -> str:
    """``A 0.810, ahead of B 0.400 and C 0.100`` (at most :data:`TOP_ALTERNATIVES` named)."""
    shown = [f"{_label(a)} {v:.3f}" for a, v in values[:TOP_ALTERNATIVES]]
    more = len(values) - len(shown)
    if more:
        shown.append(f"{more} more")
    if len(shown) == 1:
        return shown[0]
    rest = shown[1:]
    tail = rest[0] if len(rest) == 1 else ", ".join(rest[:-1]) + " and " + rest[-1]
    return f"{shown[0]}, ahead of {tail}"


def _label(node: str | None) -> str:
    return short(node or "")


def short(node: str) -> str:
    """Display name of a node id: ``pain:hunger`` -> hunger, ``abstract:food`` -> lack of food,
    ``goal:Eat@Food`` -> Eat@Food, ``resource:food`` -> food."""
    prefix, sep, name = node.partition(":")
    if not sep:
        return node
    return f"lack of {name}" if prefix == "abstract" else name

