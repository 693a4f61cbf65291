"""python -m bench SUITE [ARGS]: run a measurement and print its table (see bench/README.md)."""

from __future__ import annotations

import sys
from collections.abc import Callable

# One BLAS thread, as in every server worker: importing the console script's module sets the
# variables, and must happen before anything imports NumPy.
import service.server  # noqa: F401

from . import accuracy, load, motion, perf, svg, transport

SUITES: dict[str, Callable[[list[str]], None]] = {
    "accuracy": accuracy.main,
    "load": load.main,
    "motion": motion.main,
    "perf": perf.main,
    "transport": transport.main,
    "svg": svg.main,
}


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in SUITES:
        print(f"usage: python -m bench {{{','.join(SUITES)}}} [args]", file=sys.stderr)
        return 2
    SUITES[argv[0]](argv[1:])
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
