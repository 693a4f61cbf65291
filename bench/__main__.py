"""python -m bench [accuracy]: run a measurement and print its table."""

from __future__ import annotations

import sys

from . import accuracy

SUITES = {"accuracy": accuracy.main}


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
