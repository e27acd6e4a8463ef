campaign: x
tasks:
  t: {stage: noop}
---
campaign: y
tasks:
  u: {stage: noop}
