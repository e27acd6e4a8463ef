#!/usr/bin/env python3
"""Instructions executed per machine instruction of one function, from a callgrind profile taken with
--dump-instr=yes, laid over `objdump -d` of that function (callgrind_annotate shows source lines only).

    valgrind --tool=callgrind --dump-instr=yes --callgrind-out-file=cg.out \\
        --toggle-collect='dpiflow::dem::System::run*' \\
        build/bench/dem_agglomerate bench/data/agglomerate-2151.data 600 2e-6
    python3 bench/callgrind_asm.py cg.out build/bench/dem_agglomerate \\
        'void dpiflow::dem::System::compute_forces<14u>()' [--band LO HI]

Prints "count address instruction" for each instruction of the function; with --band, only those executed
LO..HI times, then a tally of their mnemonics (e.g. the block run once per drug and step: 600 x 2150 =
1.29e6, --band 1200000 1300000)."""
import collections
import subprocess
import sys


def counts(path):
    """Address -> executions; positions 'instr line', absolute, +N/-N relative or * (same)."""
    cnt = collections.Counter()
    ins = line = 0

    def pos(tok, prev):
        if tok == "*":
            return prev
        if tok[0] in "+-":
            return prev + int(tok, 0)
        return int(tok, 0)

    skip = False
    for row in open(path):
        if row.startswith("calls="):
            skip = True  # the next cost line is the call's inclusive cost, not this instruction's
            continue
        if not row or row[0] not in "0123456789+-*":
            continue
        parts = row.split()
        if len(parts) < 3:
            continue
        ins, line = pos(parts[0], ins), pos(parts[1], line)
        if skip:
            skip = False
            continue
        cnt[ins] += int(parts[2])
    return cnt


def main(argv):
    if len(argv) < 4:
        sys.exit(__doc__)
    prof, binary, func = argv[1:4]
    band = None
    if len(argv) >= 7 and argv[4] == "--band":
        band = (int(argv[5]), int(argv[6]))
    cnt = counts(prof)
    asm = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-C", binary], capture_output=True,
                         text=True, check=True).stdout.splitlines()
    inside, tally = False, collections.Counter()
    for row in asm:
        if row.endswith("<" + func + ">:"):
            inside = True
            continue
        if inside and not row.strip():
            break
        if not inside or ":" not in row:
            continue
        addr, text = row.split(":", 1)
        try:
            a = int(addr, 16)
        except ValueError:
            continue
        c = cnt.get(a, 0)
        if band and not band[0] <= c <= band[1]:
            continue
        print(f"{c:>12} {addr.strip()} {text.strip()}")
        if text.split():
            tally[text.split()[0]] += 1
    if band:
        print(f"{sum(tally.values())} instructions in the band:",
              ", ".join(f"{n} {m}" for m, n in tally.most_common()))


if __name__ == "__main__":
    main(sys.argv)
