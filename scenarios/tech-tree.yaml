format: 1
name: tech-tree
description: >-
  A Crafter-like tech tree: rules that use several resources at once (a stone sword takes wood
  and stone), tools that are kept (a pickaxe to mine stone, a sword to hunt) and a place (a
  table to craft at). Tools and the table start absent (availability 0) and, once made, are
  never used up; wood, stone and meat are consumed. Hunger is relieved by eating meat, meat
  comes from hunting with a stone sword; thirst by drinking. Crafter's own rules are not
  copied: this is a world in the same spirit, with the paper's availability semantics.
seed: 1
steps: 20000
sensors: [Water, Cow, Tree, Stone, Ground]
motors: [Drink, Eat, Do, PlaceTable, MakeWoodPickaxe, MakeStoneSword]
pains:
  hunger: {rate: 0.01, threshold: 0.2}
  thirst: {rate: 0.01, threshold: 0.2}
resources:
  meat: {tau: 3, initial_used: 6}
  wood: {tau: 3, initial_used: 6}
  stone: {tau: 3, initial_used: 6}
  table: {tau: 1, initial_used: 1000}          # availability exp(-1000) = 0: not placed yet
  wood_pickaxe: {tau: 1, initial_used: 1000}
  stone_sword: {tau: 1, initial_used: 1000}
rules:
  - {sensor: Water,  motor: Drink, relieves: thirst}
  - {sensor: Cow,    motor: Eat,   relieves: hunger, consumes: meat}
  - {sensor: Cow,    motor: Do,    restores: meat, amount: 3, requires: stone_sword}
  - {sensor: Tree,   motor: Do,    restores: wood, amount: 3}
  - {sensor: Stone,  motor: Do,    restores: stone, amount: 3, requires: wood_pickaxe}
  - {sensor: Ground, motor: PlaceTable,      restores: table, consumes: {wood: 2}}
  - {sensor: Ground, motor: MakeWoodPickaxe, restores: wood_pickaxe, consumes: wood,
     requires: table}
  - {sensor: Ground, motor: MakeStoneSword,  restores: stone_sword, consumes: [wood, stone],
     requires: table}
environment:
  mode: normal
