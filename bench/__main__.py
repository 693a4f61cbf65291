"""python -m bench [accuracy] [motion]: run measurements and print their tables."""

from __future__ import annotations

import sys

from . import accuracy, motion

SUITES = {"accuracy": accuracy.main, "motion": motion.main}


def main(argv: list[str]) -> int:
    names = argv or list(SUITES)
    unknown = [n for n in names if n not in SUITES]
    if unknown:
        print(f"unknown suite(s) {unknown}; choose from {sorted(SUITES)}", file=sys.stderr)
        return 2
    for name in names:
        print(f"== {name}")
        SUITES[name]()
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
