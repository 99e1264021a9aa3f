# A branching household economy (not a chain): food comes from the grocery (costs money) or
# the garden (costs water); water from the well also costs money, so money is consumed by two
# rules; Rock, Cloud and Kick do nothing (distractors). Written for the ML agent's docs:
# docs/ml-agent.md shows it learns this world (python tools/experiments/ml_experiments.py scenarios).
format: 1
name: household
description: "Branching dependencies: two ways to restore food, money consumed by two rules, distractor objects and a distractor motor."
seed: 1
steps: 20000
sensors: [Food, Grocery, Garden, Well, Bank, Office, Rock, Cloud]
motors: [Eat, Buy, Pick, Draw, Withdraw, Work, Kick]
pains:
  hunger: {rate: 0.02, threshold: 0.2}
resources:
  food:  {tau: 4.0}
  money: {tau: 4.0}
  water: {tau: 3.0}
  limit: {tau: 4.0}
rules:
  - {sensor: Food,    motor: Eat,      relieves: hunger, consumes: food}
  - {sensor: Grocery, motor: Buy,      restores: food,   consumes: money, amount: 2.0}
  - {sensor: Garden,  motor: Pick,     restores: food,   consumes: water, amount: 1.0}
  - {sensor: Well,    motor: Draw,     restores: water,  consumes: money, amount: 2.0}
  - {sensor: Bank,    motor: Withdraw, restores: money,  consumes: limit, amount: 2.0}
  - {sensor: Office,  motor: Work,     restores: limit,  amount: 2.0}
environment:
  mode: normal
  stages:                 # used with --mode graded
    - {at: 0,    add: [Food, Grocery, Garden]}
    - {at: 600,  add: [Well, Bank]}
    - {at: 1200, add: [Office, Rock, Cloud, Kick]}
