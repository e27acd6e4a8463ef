# Shared by bench/engine_*.sh: the dpiflow binary, a scratch directory, workflow generators.
# BUILD (default build/) is where dpiflow was built; the scripts never run from ctest.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=${BUILD:-$ROOT/build}
DPIFLOW=${DPIFLOW:-$BUILD/engine/cli/dpiflow}
PEERS=${PEERS:-$ROOT/../shared/bench/engine-peers}
WORK=${WORK:-$(mktemp -d /tmp/dpiflow-bench-XXXXXX)}
mkdir -p "$WORK"
[ -x "$DPIFLOW" ] || { echo "build dpiflow first (bash .ci/build): $DPIFLOW not found" >&2; exit 2; }
command -v hyperfine >/dev/null || { echo "hyperfine is not installed (bash .ci/install-deps)" >&2; exit 2; }
echo "dpiflow: $DPIFLOW ($("$DPIFLOW" --version))"
echo "date: $(date -u '+%Y-%m-%d %H:%M:%S UTC'); scratch: $WORK"
echo "machine: $(nproc) cores; uptime: $(uptime)"

# noop_workflow FILE N EXECUTOR: N independent trivial noop tasks (x = 1..N).
noop_workflow() {
  local file=$1 n=$2 executor=$3
  {
    echo "campaign: bench-$executor-$n"
    echo "store: bench.sqlite"
    echo "tasks:"
    echo "  t:"
    echo "    stage: noop"
    echo "    executor: $executor"
    echo "    sweep:"
    printf "      x: ["
    seq -s, 1 "$n" | tr -d '\n'
    echo "]"
  } >"$file"
}

# median_of JSON: the median (s) of hyperfine's first result.
median_of() { sed -n 's/.*"median": *\([0-9.e+-]*\).*/\1/p' "$1" | head -1; }
