"""Hand-made step events for the trace tests: an ML run and a TD-FALCON run in miniature."""

from __future__ import annotations

from cogarch.events import Learned, PainReading, StepEvent

HUNGER = "pain:hunger"
LACK_FOOD = "abstract:food"


def ml_events() -> list[StepEvent]:
    """Five ML steps: curious, a first edge, planned (same winner), winner change, planned."""
    return [
        StepEvent(step=0, agent="ml", action="Eat@Grocery", reason="curious",
                  pains=(PainReading(HUNGER, 0.0, True),), outcome="nothing"),
        StepEvent(step=1, agent="ml", action="Eat@Food", reason="curious",
                  pains=(PainReading(HUNGER, 0.02, True),), outcome="hunger -0.02, food -0.22",
                  learned=(Learned("edge", "goal:Eat@Food -relieves-> pain:hunger", "", 0.5),
                           Learned("abstract_pain", LACK_FOOD, "lack of food"))),
        StepEvent(step=2, agent="ml", action="Eat@Food", reason="planned",
                  pains=(PainReading(HUNGER, 0.62, True), PainReading(LACK_FOOD, 0.14, False)),
                  winner=HUNGER, plan=(HUNGER, "goal:Eat@Food"), outcome="hunger -0.62"),
        StepEvent(step=3, agent="ml", action="Buy@Grocery", reason="planned",
                  pains=(PainReading(HUNGER, 0.3, True), PainReading(LACK_FOOD, 0.45, False)),
                  winner=LACK_FOOD, plan=(LACK_FOOD, "goal:Buy@Grocery"), outcome="food +0.22"),
        StepEvent(step=4, agent="ml", action="Buy@Grocery", reason="planned",
                  pains=(PainReading(HUNGER, 0.32, True), PainReading(LACK_FOOD, 0.40, False)),
                  winner=LACK_FOOD, plan=(LACK_FOOD, "goal:Buy@Grocery"), outcome="nothing"),
    ]


def chain_event() -> StepEvent:
    return StepEvent(
        step=12, agent="ml", action="Buy@Grocery", reason="planned",
        pains=(PainReading(HUNGER, 0.62, True), PainReading(LACK_FOOD, 0.14, False)),
        winner=HUNGER, plan=(HUNGER, "goal:Eat@Food", "goal:Buy@Grocery"), outcome="food +0.22",
        learned=(Learned("weight", "goal:Buy@Grocery -restores-> resource:food", "strengthened",
                         0.6),),
    )


def falcon_event() -> StepEvent:
    return StepEvent(
        step=7, agent="falcon", action="Eat@Food", reason="exploit",
        pains=(PainReading(HUNGER, 0.5, True),), outcome="hunger -0.50",
        q_values=(("Eat@Food", 0.812), ("Buy@Grocery", 0.6), ("Work@Office", 0.4),
                  ("Play@Sandbox", 0.3), ("Study@School", 0.1)),
        td_error=-0.0421, categories=14,
        learned=(Learned("category", "category 14", "new", 14),),
    )
