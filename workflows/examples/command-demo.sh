#!/bin/sh
# A toy external simulator for the `command` stage (workflows/examples/command-demo.yaml).
# stdin: the task's input document (JSON: stage, key, params, upstream, work_dir, artefact_dir).
# stdout: one JSON object, the task's result.
#   no upstream:   {"x": x, "square": x*x}
#   with upstream: {"inputs": n, "total": sum of the upstream squares}   (the fan-in task)
# Plain POSIX sh + awk, so that it runs on a bare Debian; a real simulator would use a JSON library.
exec awk '
  { doc = doc $0 }
  END {
    up = substr(doc, index(doc, "\"upstream\":"))
    if (index(up, "\"upstream\":[]") == 1) {
      params = substr(doc, index(doc, "\"params\":{"))
      params = substr(params, 1, index(params, "}"))
      if (!match(params, /"x":[-+]?[0-9][0-9.eE+-]*/)) { print "command-demo: no x in params" > "/dev/stderr"; exit 2 }
      x = substr(params, RSTART + 4, RLENGTH - 4) + 0
      printf "{\"x\": %.17g, \"square\": %.17g}\n", x, x * x
    } else {
      n = 0; total = 0
      while (match(up, /"square":[-+]?[0-9][0-9.eE+-]*/)) {
        total += substr(up, RSTART + 9, RLENGTH - 9) + 0; n++
        up = substr(up, RSTART + RLENGTH)
      }
      printf "{\"inputs\": %d, \"total\": %.17g}\n", n, total
    }
  }'
