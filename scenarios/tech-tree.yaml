format: 1
name: tech-tree
description: >-
  A Crafter-like tech tree: rules that use several resources at once (a sword takes wood and
  stone), tools and places that are kept (a pickaxe to mine stone, a table to craft at) and a
  tool that wears (each hunt uses some of the sword's edge, so swords are made again and
  again). The pickaxe, the table and the sword start absent (availability 0); once made, the
  pickaxe and the table are never used up. Hunger is relieved by eating meat, meat comes from
  hunting with a sword; thirst by drinking. Crafter's own rules are not copied: this is a
  world in the same spirit, with the paper's availability semantics.
seed: 1
steps: 20000
sensors: [Water, Cow, Tree, Stone, Ground]
motors: [Drink, Eat, Do, PlaceTable, MakeWoodPickaxe, MakeSword]
pains:
  hunger: {rate: 0.01, threshold: 0.2}
  thirst: {rate: 0.01, threshold: 0.2}
resources:
  meat: {tau: 3, initial_used: 6}
  wood: {tau: 3, initial_used: 6}
  stone: {tau: 3, initial_used: 6}
  sword: {tau: 4, initial_used: 1000}          # availability exp(-1000 / 4) = 0: none yet
  table: {tau: 1, initial_used: 1000}
  wood_pickaxe: {tau: 1, initial_used: 1000}
rules:
  - {sensor: Water,  motor: Drink, relieves: thirst}
  - {sensor: Cow,    motor: Eat,   relieves: hunger, consumes: meat}
  - {sensor: Cow,    motor: Do,    restores: meat, amount: 3, consumes: sword}
  - {sensor: Tree,   motor: Do,    restores: wood, amount: 3}
  - {sensor: Stone,  motor: Do,    restores: stone, amount: 3, requires: wood_pickaxe}
  - {sensor: Ground, motor: PlaceTable,      restores: table, consumes: {wood: 2}}
  - {sensor: Ground, motor: MakeWoodPickaxe, restores: wood_pickaxe, consumes: wood,
     requires: table}
  - {sensor: Ground, motor: MakeSword,       restores: sword, consumes: [wood, stone],
     requires: table}
environment:
  mode: normal
