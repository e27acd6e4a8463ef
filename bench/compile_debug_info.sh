#!/usr/bin/env bash
# What debug information costs the compile: each FILE compiled once with -g, -g1 and -g0 (its command from
# BUILD/compile_commands.json, ccache bypassed, output to a scratch file). docs/results/ci.md.
# Usage: bash bench/compile_debug_info.sh [BUILD] FILE...   (FILE relative to the repository root)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
shift || true
python3 - "$BUILD" "$@" <<'PY'
import json, os, shlex, subprocess, sys, time
build, files = sys.argv[1], sys.argv[2:]
cc = json.load(open(os.path.join(build, "compile_commands.json")))
root = os.getcwd()
print("file  -g  -g1  -g0  (seconds)")
for f in files:
    e = next(x for x in cc if os.path.relpath(x["file"], root) == f)
    args = [a for a in shlex.split(e["command"]) if a != "-g"]
    if "ccache" in os.path.basename(args[0]):
        args = args[1:]
    args[args.index("-o") + 1] = "/tmp/compile-debug-info.o"
    times = []
    for g in ("-g", "-g1", "-g0"):
        t = time.time()
        subprocess.run(args + [g], cwd=e["directory"], check=True)
        times.append(f"{time.time() - t:.2f}")
    print(f, *times)
PY
