"""Hand-made step events for the trace tests: an ML run and a TD-FALCON run in miniature.

Thresholds are the paper-6 ones: 0.2 for hunger, 0.4 (the ML default) for abstract pains.
"""

from __future__ import annotations

from cogarch.events import Learned, PainReading, StepEvent

HUNGER = "pain:hunger"
LACK_FOOD = "abstract:food"


def hunger(value: float) -> PainReading:
    return PainReading(HUNGER, value, True, 0.2)


def lack_food(value: float) -> PainReading:
    return PainReading(LACK_FOOD, value, False, 0.4)


def ml_events() -> list[StepEvent]:
    """Six ML steps: curious, a first edge, planned, winner change, planned, bored."""
    return [
        StepEvent(step=0, agent="ml", action="Eat@Grocery", reason="curious",
                  pains=(hunger(0.0),), outcome="nothing"),
        StepEvent(step=1, agent="ml", action="Eat@Food", reason="curious",
                  pains=(hunger(0.02),), outcome="hunger -0.02, food -0.22",
                  learned=(Learned("edge", "goal:Eat@Food -relieves-> pain:hunger", "", 0.5),
                           Learned("abstract_pain", LACK_FOOD, "lack of food"))),
        StepEvent(step=2, agent="ml", action="Eat@Food", reason="planned",
                  pains=(hunger(0.62), lack_food(0.14)),
                  winner=HUNGER, plan=(HUNGER, "goal:Eat@Food"), outcome="hunger -0.62"),
        StepEvent(step=3, agent="ml", action="Buy@Grocery", reason="planned",
                  pains=(hunger(0.3), lack_food(0.45)),
                  winner=LACK_FOOD, plan=(LACK_FOOD, "goal:Buy@Grocery"), outcome="food +0.22"),
        StepEvent(step=4, agent="ml", action="Buy@Grocery", reason="planned",
                  pains=(hunger(0.32), lack_food(0.40)),
                  winner=LACK_FOOD, plan=(LACK_FOOD, "goal:Buy@Grocery"), outcome="nothing"),
        StepEvent(step=5, agent="ml", action="Eat@Food", reason="planned",
                  pains=(hunger(0.04), lack_food(0.3996)),
                  winner=HUNGER, plan=(HUNGER, "goal:Eat@Food"), outcome="hunger -0.04"),
    ]


def chain_event() -> StepEvent:
    return StepEvent(
        step=12, agent="ml", action="Buy@Grocery", reason="planned",
        pains=(hunger(0.62), lack_food(0.14)),
        winner=HUNGER, plan=(HUNGER, "goal:Eat@Food", "goal:Buy@Grocery"), outcome="food +0.22",
        learned=(Learned("weight", "goal:Buy@Grocery -restores-> resource:food", "strengthened",
                         0.6),),
    )


def falcon_event() -> StepEvent:
    return StepEvent(
        step=7, agent="falcon", action="Eat@Food", reason="exploit",
        pains=(hunger(0.5),), outcome="hunger -0.50",
        q_values=(("Eat@Food", 0.812), ("Buy@Grocery", 0.6), ("Work@Office", 0.4),
                  ("Play@Sandbox", 0.3), ("Study@School", 0.1)),
        td_error=-0.0421, categories=14,
        learned=(Learned("category", "category 14", "new", 14),),
    )
