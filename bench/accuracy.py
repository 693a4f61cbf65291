"""Worst error of every conversion path against scipy (the same measurement the tests assert)."""

from __future__ import annotations

from tests.oracle import measure


def main(argv: list[str] | None = None) -> None:
    errors = measure()
    width = max(map(len, errors))
    print(f"{'path':<{width}}  worst error vs scipy")
    for path, error in errors.items():
        print(f"{path:<{width}}  {error:.2e}")


if __name__ == "__main__":
    main()
