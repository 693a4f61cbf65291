"""The ``rotation`` command line: the service's answers from a shell.

Exit status: 0 the answer is on stdout; 1 the service answered with a problem (its status,
title and detail on stderr); 2 a usage error (argparse's); 3 the service could not be reached
(connection refused, timeout: httpx's message on stderr).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Iterator, Sequence
from typing import Any

import httpx
import numpy as np

from . import __version__
from .client import DEFAULT_TIMEOUT, Client
from .errors import ProblemError

DEFAULT_URL = "http://127.0.0.1:8000"

#: Rotation types and the order of their values on the command line.
ROTATION_ARGS = {
    "cardan": "AX AY AZ            X, then Y, then Z about the fixed axes",
    "euler": "SEQ [FRAME] A1 A2 A3  e.g. zyx intrinsic 30 20 10 (FRAME: extrinsic or intrinsic)",
    "axis_angle": "X Y Z ANGLE         the angle about the axis (x, y, z)",
    "rotation_vector": "X Y Z               axis times angle",
    "quaternion": "W X Y Z             scalar first",
    "matrix": "M11 M12 ... M33     nine numbers, row by row, in --vectors convention",
    "ypr": "YAW PITCH ROLL      as the preset defines them (servers with API v1 part 2)",
    "mrp": "X Y Z               modified Rodrigues parameters (API v1 part 2)",
}
ROTATION_HELP = "rotation types and the order of their values:\n" + "\n".join(
    f"  {name:<16} {args}" for name, args in ROTATION_ARGS.items()
)
COUNTS = {"cardan": 3, "axis_angle": 4, "rotation_vector": 3, "quaternion": 4, "matrix": 9,
          "ypr": 3, "mrp": 3}  # fmt: skip


class UsageError(Exception):
    pass


def _numbers(kind: str, values: Sequence[str], count: int) -> list[float]:
    if len(values) != count:
        raise UsageError(
            f"{kind} takes {count} numbers ({ROTATION_ARGS[kind].split('  ')[0].strip()}), "
            f"got {len(values)}"
        )
    try:
        return [float(v) for v in values]
    except ValueError as exc:
        raise UsageError(f"{kind}: {exc}") from None


def parse_rotation(tokens: Sequence[str]) -> dict[str, Any]:
    """A rotation from ``TYPE VALUES...`` (see :data:`ROTATION_ARGS`)."""
    if not tokens:
        raise UsageError("a rotation is TYPE VALUES..., e.g. cardan 10 20 30")
    kind, *values = tokens
    if kind not in ROTATION_ARGS:
        raise UsageError(f"unknown rotation type {kind!r}; one of {', '.join(ROTATION_ARGS)}")
    if kind == "euler":
        if not values:
            raise UsageError("euler takes SEQ [FRAME] A1 A2 A3")
        spec: dict[str, Any] = {"type": "euler", "sequence": values[0]}
        values = values[1:]
        if values and values[0] in ("extrinsic", "intrinsic"):
            spec["frame"] = values.pop(0)
        spec["angles"] = _numbers(kind, values, 3)
        return spec
    numbers = _numbers(kind, values, COUNTS[kind])
    if kind == "cardan":
        return {"type": kind, "angles": numbers}
    if kind == "axis_angle":
        return {"type": kind, "axis": numbers[:3], "angle": numbers[3]}
    if kind in ("rotation_vector", "mrp"):
        return {"type": kind, "vector": numbers}
    if kind == "quaternion":
        return {"type": kind, **dict(zip("wxyz", numbers, strict=True))}
    if kind == "matrix":
        return {"type": kind, "matrix": [numbers[0:3], numbers[3:6], numbers[6:9]]}
    return {"type": kind, **dict(zip(("yaw", "pitch", "roll"), numbers, strict=True))}


def read_points(args: argparse.Namespace) -> np.ndarray[Any, Any] | None:
    """Points from --point X Y Z (repeated) or --points FILE (.npy, or text: x y z per line;
    - for stdin)."""
    if args.point and args.points:
        raise UsageError("give --point or --points, not both")
    if args.point:
        return np.array(args.point, dtype=np.float64)
    if not args.points:
        return None
    try:
        if args.points == "-":
            return np.loadtxt(sys.stdin, dtype=np.float64, ndmin=2)
        if args.points.endswith(".npy"):
            return np.asarray(np.load(args.points, allow_pickle=False), dtype=np.float64)
        return np.loadtxt(args.points, dtype=np.float64, ndmin=2)
    except (OSError, ValueError) as exc:
        raise UsageError(f"--points {args.points}: {exc}") from None


def conventions(args: argparse.Namespace) -> dict[str, Any]:
    fields: dict[str, Any] = {
        "preset": args.preset,
        "unit": args.unit,
        "vectors": args.vectors,
        "handedness": args.handedness,
        "output_handedness": args.output_handedness,
        "axes": args.axes,
        "output_axes": args.output_axes,
    }
    if args.euler:
        fields["euler"] = {"sequence": args.euler[0], "frame": args.euler[1]}
    if getattr(args, "to", None):
        fields["to"] = [form for item in args.to for form in item.split(",") if form]
    return {k: v for k, v in fields.items() if v is not None}


# --- output -------------------------------------------------------------------------------


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON")


def to_json(answer: Any) -> str:
    return json.dumps(answer, default=_plain, separators=(",", ":"))


def _cell(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return json.dumps(value)
    if isinstance(value, float):
        return f"{value:.12g}"
    return str(value)


def _rows(value: Any, path: str) -> Iterator[tuple[str, str]]:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, dict):
        for name, item in value.items():
            yield from _rows(item, f"{path}.{name}" if path else name)
    elif isinstance(value, list) and value and all(isinstance(v, dict | list) for v in value):
        for i, item in enumerate(value):
            yield from _rows(item, f"{path}[{i}]")
    elif isinstance(value, list):
        yield path, "  ".join(_cell(v) for v in value)
    else:
        yield path, _cell(value)


def to_table(answer: Any) -> str:
    """Two columns: the path of every value in the answer, and the value (numbers of a vector
    or a matrix row side by side)."""
    rows = list(_rows(answer, ""))
    width = max((len(path) for path, _ in rows), default=0)
    return "\n".join(f"{path:<{width}}  {text}".rstrip() for path, text in rows)


# --- the parser ---------------------------------------------------------------------------


class _Formatter(argparse.RawDescriptionHelpFormatter):
    pass


def _connection_options(parser: argparse.ArgumentParser, *, top: bool) -> None:
    # On the top-level parser with their defaults, on the subcommands without (SUPPRESS), so
    # that `rotation --url U convert ...` and `rotation convert ... --url U` both work.
    def default(value: Any) -> Any:
        return value if top else argparse.SUPPRESS

    group = parser.add_argument_group("connection and output")
    group.add_argument(
        "--url",
        default=default(None),
        help=f"service URL (default: $ROTATION_URL, else {DEFAULT_URL})",
    )
    group.add_argument(
        "--api-key", default=default(None), help="sent as X-API-Key (default: $ROTATION_API_KEY)"
    )
    group.add_argument(
        "--timeout",
        type=float,
        default=default(DEFAULT_TIMEOUT),
        help=f"seconds (default {DEFAULT_TIMEOUT:g})",
    )
    group.add_argument("--format", choices=("json", "table"), default=default("json"),
                       help="json (default): the answer as the service's JSON, one line; "
                       "table: one value per line")  # fmt: skip


def _convention_options(parser: argparse.ArgumentParser, *, forms: bool) -> None:
    group = parser.add_argument_group("conventions (docs/conventions.md; default: the preset's)")
    group.add_argument("--preset", help="dxlib (default), directx, opengl, scipy, ros, ...")
    group.add_argument("--unit", choices=("rad", "deg"), help="of every angle (default rad)")
    group.add_argument("--vectors", choices=("row", "column"), help="how matrices are written")
    group.add_argument("--handedness", choices=("left", "right"), help="of the inputs")
    group.add_argument("--output-handedness", choices=("left", "right"), help="of the outputs")
    group.add_argument("--axes", help="what +x +y +z point to, e.g. RUF (API v1 part 2)")
    group.add_argument("--output-axes", help="axes of the outputs (API v1 part 2)")
    group.add_argument("--euler", nargs=2, metavar=("SEQUENCE", "FRAME"),
                       help="the euler output's convention, e.g. zyx intrinsic")  # fmt: skip
    if forms:
        group.add_argument("--to", action="append", metavar="FORM[,FORM]",
                           help="output forms: quaternion, matrix, cardan, euler, axis_angle, "
                           "rotation_vector (repeatable; default all)")  # fmt: skip


def _point_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("points")
    group.add_argument("--point", nargs=3, type=float, action="append", metavar=("X", "Y", "Z"),
                       help="a point (repeatable)")  # fmt: skip
    group.add_argument("--points", metavar="FILE",
                       help="points from a .npy file (n, 3), or text with x y z per line "
                       "(- for stdin)")  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rotation",
        formatter_class=_Formatter,
        description="Ask the rotation service from a shell. The answer is the service's JSON "
        "on stdout.\nExit status: 0 ok, 1 the service answered with a problem (detail on "
        "stderr), 2 usage error, 3 service not reachable.",
        epilog="examples:\n"
        "  rotation convert cardan 10 20 30 --unit deg --to quaternion\n"
        "  rotation rotate axis_angle 0 0 1 90 --unit deg --point 1 0 0\n"
        "  rotation slerp --start cardan 0 0 0 --end cardan 0 0 90 --unit deg --frames 3\n"
        '  echo \'{"rotation": {"type": "cardan", "angles": [0, 0, 1]}}\' '
        "| rotation call convert\n\n"
        "'rotation COMMAND --help' for each command's arguments.",
    )
    parser.add_argument("--version", action="version", version=f"rotation {__version__}")
    _connection_options(parser, top=True)
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    parser.set_defaults(parser=parser)

    convert = commands.add_parser(
        "convert",
        help="one rotation in other forms (POST /v1/convert)",
        formatter_class=_Formatter,
        description="Convert one rotation, given as TYPE VALUES..., into the forms of --to.",
        epilog=ROTATION_HELP + "\n\nexamples:\n"
        "  rotation convert cardan 10 20 30 --unit deg --to quaternion --preset unity\n"
        "  rotation convert quaternion 1 0 0 1 --to matrix,euler --euler zyx intrinsic\n"
        "  rotation convert euler zxy extrinsic 10 20 30 --unit deg --format table\n"
        "(a value that starts with -, such as -1e-3, may be given after --)",
    )
    convert.add_argument("rotation", nargs="+", metavar="TYPE VALUES", help="see below")
    _convention_options(convert, forms=True)
    _connection_options(convert, top=False)
    convert.set_defaults(parser=convert)

    rotate = commands.add_parser(
        "rotate",
        help="rotate points (POST /v1/rotate)",
        formatter_class=_Formatter,
        description="Rotate points by one rotation (v' = v R with row vectors); the points "
        "come out the same in either --vectors convention.",
        epilog=ROTATION_HELP + "\n\nexamples:\n"
        "  rotation rotate axis_angle 0 0 1 90 --unit deg --point 1 0 0 --point 0 0 1\n"
        "  rotation rotate cardan 0 0 1.5708 --points points.npy --format table",
    )
    rotate.add_argument("rotation", nargs="+", metavar="TYPE VALUES", help="see below")
    _point_options(rotate)
    _convention_options(rotate, forms=False)
    _connection_options(rotate, top=False)
    rotate.set_defaults(parser=rotate)

    slerp = commands.add_parser(
        "slerp",
        help="frames between two rotations (POST /v1/slerp)",
        formatter_class=_Formatter,
        description="Interpolate from --start (t = 0) to --end (t = 1), both TYPE VALUES...",
        epilog=ROTATION_HELP + "\n\nexamples:\n"
        "  rotation slerp --start cardan 0 0 0 --end cardan 0 0 90 --unit deg --frames 3 "
        "--to quaternion\n"
        "  rotation slerp --start quaternion 1 0 0 0 --end axis_angle 0 1 0 180 --unit deg "
        "--times 0 0.25 1 --point 1 0 0",
    )
    slerp.add_argument("--start", nargs="+", required=True, metavar="TYPE VALUES")
    slerp.add_argument("--end", nargs="+", required=True, metavar="TYPE VALUES")
    count = slerp.add_mutually_exclusive_group(required=True)
    count.add_argument("--frames", type=int, help="equally spaced frames, both ends included")
    count.add_argument("--times", nargs="+", type=float, metavar="T", help="fractions to sample")
    slerp.add_argument("--method", help="slerp (default), nlerp or cardan_lerp")
    slerp.add_argument("--path", choices=("shortest", "direct"), help="default shortest")
    _point_options(slerp)
    _convention_options(slerp, forms=True)
    _connection_options(slerp, top=False)
    slerp.set_defaults(parser=slerp)

    call = commands.add_parser(
        "call",
        help="any operation, with a JSON request from a file or stdin",
        formatter_class=_Formatter,
        description="Send a JSON request to PATH (e.g. convert, transform/apply, /healthz; "
        "a PATH without a leading / is under /v1/) and print the answer. The request is read "
        "from FILE, or from stdin when FILE is - or not given; --get sends a GET instead.",
        epilog="examples:\n"
        "  rotation call transform/decompose request.json --format table\n"
        '  echo \'{"rotation": {"type": "cardan", "angles": [0, 0, 1]}, '
        '"to": ["matrix"]}\' | rotation call convert\n'
        "  rotation call --get /healthz",
    )
    call.add_argument("path", metavar="PATH")
    call.add_argument("file", nargs="?", metavar="FILE", help="the JSON request (- for stdin)")
    call.add_argument("--get", action="store_true", help="GET PATH, with no request body")
    _connection_options(call, top=False)
    call.set_defaults(parser=call)
    return parser


def _request(args: argparse.Namespace, client: Client) -> Any:
    if args.command == "convert":
        return client.convert(rotation=parse_rotation(args.rotation), **conventions(args))
    if args.command == "rotate":
        points = read_points(args)
        if points is None:
            raise UsageError("give the points with --point X Y Z or --points FILE")
        rotation = parse_rotation(args.rotation)
        return client.rotate(rotation=rotation, points=points, **conventions(args))
    if args.command == "slerp":
        return client.slerp(start=parse_rotation(args.start), end=parse_rotation(args.end),
                            frames=args.frames, times=args.times, method=args.method,
                            path=args.path, points=read_points(args),
                            **conventions(args))  # fmt: skip
    if args.get:
        if args.file:
            raise UsageError("--get sends no request body; drop FILE")
        return client.call(args.path, method="GET")
    if args.file in (None, "-"):
        if args.file is None and sys.stdin.isatty():
            raise UsageError("give the JSON request as FILE or on stdin (or --get)")
        body = sys.stdin.buffer.read()
    else:
        try:
            with open(args.file, "rb") as f:
                body = f.read()
        except OSError as exc:
            raise UsageError(f"{args.file}: {exc.strerror}") from None
    return client.call(args.path, body)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    url = args.url or os.environ.get("ROTATION_URL") or DEFAULT_URL
    api_key = args.api_key or os.environ.get("ROTATION_API_KEY") or None
    try:
        with Client(url, api_key, timeout=args.timeout) as client:
            answer = _request(args, client)
    except UsageError as exc:
        args.parser.error(str(exc))  # exits with 2
    except ProblemError as exc:
        print(f"rotation: {exc.status} {exc.title}: {exc.detail}", file=sys.stderr)
        for error in exc.errors[1:] if len(exc.errors) > 1 else []:
            loc = ".".join(str(part) for part in error.get("loc", []))
            print(f"  {loc}: {error.get('msg')}", file=sys.stderr)
        return 1
    except httpx.TransportError as exc:
        print(f"rotation: cannot get an answer from {url}: {type(exc).__name__}: {exc}",
              file=sys.stderr)  # fmt: skip
        return 3
    print(to_table(answer) if args.format == "table" else to_json(answer))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
