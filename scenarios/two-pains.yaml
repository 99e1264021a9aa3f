# Two primitive pains competing for attention (hunger and thirst), each with its own supply
# chain, plus distractors (Stone, Tree and the motor Throw do nothing). Written for the ML
# agent's docs: docs/ml-agent.md shows it learns this world (python tools/experiments/ml_experiments.py
# scenarios).
format: 1
name: two-pains
description: "Hunger and thirst compete; food is bought with money, water fetched with stamina; distractor objects and a distractor motor."
seed: 1
steps: 20000
sensors: [Food, Water, Market, Spring, Bank, Bench, Stone, Tree]
motors: [Eat, Drink, Buy, Fetch, Withdraw, Rest, Throw]
pains:
  hunger: {rate: 0.015, threshold: 0.2}
  thirst: {rate: 0.025, threshold: 0.2}
resources:
  food:    {tau: 4.0}
  water:   {tau: 4.0}
  money:   {tau: 4.0}
  stamina: {tau: 4.0}
rules:
  - {sensor: Food,   motor: Eat,      relieves: hunger, consumes: food}
  - {sensor: Water,  motor: Drink,    relieves: thirst, consumes: water}
  - {sensor: Market, motor: Buy,      restores: food,   consumes: money,   amount: 2.0}
  - {sensor: Spring, motor: Fetch,    restores: water,  consumes: stamina, amount: 2.0}
  - {sensor: Bank,   motor: Withdraw, restores: money,  amount: 2.0}
  - {sensor: Bench,  motor: Rest,     restores: stamina, amount: 2.0}
environment:
  mode: normal
  stages:                 # used with --mode graded
    - {at: 0,   add: [Food, Water, Market]}
    - {at: 500, add: [Spring, Bank]}
    - {at: 1000, add: [Bench, Stone, Tree, Throw]}
