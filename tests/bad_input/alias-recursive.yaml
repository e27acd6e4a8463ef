# a mapping that holds itself (yaml-cpp builds a cycle): crashed validate with SIGSEGV
campaign: x
sets:
  s: &s {end_time: 20 us, inner: *s}
tasks:
  t: {stage: noop}
