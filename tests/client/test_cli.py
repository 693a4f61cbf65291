"""The `rotation` command line against a live server: its stdout, stderr and exit status (0 an
answer, 1 a problem answer, 2 a usage error, 3 no answer), in-process through ``main`` and as
the installed console script."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rotation_client.cli import main

from ..servers import Server
from .conftest import API_KEY
from .support import raw

SCRIPT = Path(sys.executable).with_name("rotation")


def run(
    argv: list[str], capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, url: str
) -> tuple[int, str, str]:
    monkeypatch.setenv("ROTATION_URL", url)
    monkeypatch.delenv("ROTATION_API_KEY", raising=False)
    try:
        status = main(argv)
    except SystemExit as exit:
        status = int(exit.code or 0)
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture
def rotation(
    server: Server, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> Any:
    return lambda *argv: run(list(argv), capsys, monkeypatch, server.base)


CARDAN = {"type": "cardan", "angles": [10.0, 20.0, 30.0]}


@pytest.mark.parametrize(
    ("argv", "body"),
    [
        (["cardan", "10", "20", "30", "--unit", "deg", "--to", "quaternion"],
         {"rotation": CARDAN, "unit": "deg", "to": ["quaternion"]}),
        (["--unit", "deg", "euler", "zyx", "intrinsic", "30", "-20", "10", "--to", "matrix,euler",
          "--euler", "zxz", "extrinsic", "--preset", "scipy"],
         {"rotation": {"type": "euler", "sequence": "zyx", "frame": "intrinsic",
                       "angles": [30, -20, 10]}, "unit": "deg", "to": ["matrix", "euler"],
          "euler": {"sequence": "zxz", "frame": "extrinsic"}, "preset": "scipy"}),
        (["quaternion", "1", "0", "0", "1", "--to", "axis_angle", "--to", "cardan",
          "--handedness", "left", "--output-handedness", "right"],
         {"rotation": {"type": "quaternion", "w": 1, "x": 0, "y": 0, "z": 1},
          "to": ["axis_angle", "cardan"], "handedness": "left", "output_handedness": "right"}),
        (["axis_angle", "0", "0", "2", "90", "--unit", "deg", "--vectors", "column"],
         {"rotation": {"type": "axis_angle", "axis": [0, 0, 2], "angle": 90}, "unit": "deg",
          "vectors": "column"}),
        (["rotation_vector", "0", "0.5", "0"],
         {"rotation": {"type": "rotation_vector", "vector": [0, 0.5, 0]}}),
        (["matrix", "0", "1", "0", "-1", "0", "0", "0", "0", "1", "--to", "quaternion"],
         {"rotation": {"type": "matrix", "matrix": [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]},
          "to": ["quaternion"]}),
    ],
)  # fmt: skip
def test_convert_prints_the_json_answer(
    server: Server, rotation: Any, argv: list[str], body: dict[str, Any]
) -> None:
    status, out, err = rotation("convert", *argv)
    assert (status, err) == (0, "")
    assert out.endswith("\n") and out.count("\n") == 1
    assert json.loads(out) == raw(server.base, "/v1/convert", body)


def test_convert_table(server: Server, rotation: Any) -> None:
    status, out, _ = rotation("convert", "cardan", "10", "20", "30", "--unit", "deg",
                              "--to", "quaternion,matrix", "--format", "table")  # fmt: skip
    answer = raw(server.base, "/v1/convert", {"rotation": CARDAN, "unit": "deg",
                                              "to": ["quaternion", "matrix"]})  # fmt: skip
    q, m = answer["rotation"]["quaternion"], answer["rotation"]["matrix"]
    lines = out.splitlines()
    assert status == 0
    assert lines[0].split() == ["rotation.quaternion.w", f"{q['w']:.12g}"]
    assert lines[4].split() == ["rotation.matrix[0]", *(f"{v:.12g}" for v in m[0])]
    assert ["conventions.euler.frame", "extrinsic"] in [line.split() for line in lines]
    assert len({line.index(line.split()[1]) for line in lines}) == 1  # one value column


def test_rotate_points_given_every_way(
    server: Server, rotation: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    points = np.random.default_rng(1).normal(size=(100, 3))
    expected = raw(server.base, "/v1/rotate", {"rotation": {"type": "cardan", "angles": [1, 2, 3]},
                                               "points": points.tolist()})  # fmt: skip
    np.save(tmp_path / "p.npy", points)
    np.savetxt(tmp_path / "p.txt", points, fmt="%.17g")
    for given in (["--points", str(tmp_path / "p.npy")], ["--points", str(tmp_path / "p.txt")]):
        status, out, _ = rotation("rotate", "cardan", "1", "2", "3", *given)
        assert status == 0 and json.loads(out) == expected
    status, out, _ = rotation("rotate", "cardan", "1", "2", "3", "--point", "1", "0", "0",
                              "--point", "0", "0", "1")  # fmt: skip
    assert json.loads(out) == raw(
        server.base,
        "/v1/rotate",
        {"rotation": {"type": "cardan", "angles": [1, 2, 3]}, "points": [[1, 0, 0], [0, 0, 1]]},
    )
    monkeypatch.setattr(sys, "stdin", open(tmp_path / "p.txt"))  # noqa: SIM115 (closed by exit)
    status, out, _ = rotation("rotate", "cardan", "1", "2", "3", "--points", "-")
    sys.stdin.close()
    assert status == 0 and json.loads(out) == expected


def test_slerp(server: Server, rotation: Any) -> None:
    status, out, _ = rotation("slerp", "--start", "cardan", "0", "0", "0", "--end", "axis_angle",
                              "0", "1", "0", "-90", "--unit", "deg", "--frames", "3", "--to",
                              "quaternion", "--point", "1", "0", "0")  # fmt: skip
    assert status == 0
    assert json.loads(out) == raw(server.base, "/v1/slerp", {
        "start": {"type": "cardan", "angles": [0, 0, 0]},
        "end": {"type": "axis_angle", "axis": [0, 1, 0], "angle": -90}, "unit": "deg",
        "frames": 3, "to": ["quaternion"], "points": [[1, 0, 0]]})  # fmt: skip
    status, out, _ = rotation("slerp", "--start", "quaternion", "1", "0", "0", "0", "--end",
                              "cardan", "0", "0", "1", "--times", "0", "0.25", "--method",
                              "nlerp", "--path", "direct")  # fmt: skip
    assert json.loads(out) == raw(server.base, "/v1/slerp", {
        "start": {"type": "quaternion", "w": 1, "x": 0, "y": 0, "z": 0},
        "end": {"type": "cardan", "angles": [0, 0, 1]}, "times": [0, 0.25], "method": "nlerp",
        "path": "direct"})  # fmt: skip


def test_call_from_a_file_stdin_and_get(
    server: Server, rotation: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    body = {"matrix": [[0, 2, 0, 0], [-2, 0, 0, 0], [0, 0, 2, 0], [10, 0, 0, 1]], "unit": "deg"}
    (tmp_path / "request.json").write_text(json.dumps(body))
    expected = raw(server.base, "/v1/transform/decompose", body)
    status, out, _ = rotation("call", "transform/decompose", str(tmp_path / "request.json"))
    assert status == 0 and json.loads(out) == expected
    monkeypatch.setattr(sys, "stdin", open(tmp_path / "request.json"))  # noqa: SIM115
    status, out, _ = rotation("call", "/v1/transform/decompose", "-")
    sys.stdin.close()
    assert status == 0 and json.loads(out) == expected
    status, out, _ = rotation("call", "--get", "/healthz")
    assert (status, out) == (0, '{"status":"ok"}\n')


@pytest.mark.parametrize(
    ("argv", "stderr"),
    [
        (["convert", "quaternion", "0", "0", "0", "0"],
         "rotation: 422 Zero-length quaternion or axis: quaternion has zero length"),
        (["convert", "cardan", "1", "2", "3", "--preset", "nonesuch"],
         "rotation: 422 Request does not match the schema: "),
        (["call", "nowhere", "--get"], "rotation: 404 Not found: "),
    ],
)  # fmt: skip
def test_problem_answers_exit_1_with_the_detail_on_stderr(
    rotation: Any, argv: list[str], stderr: str
) -> None:
    status, out, err = rotation(*argv)
    assert (status, out) == (1, "")
    assert err.startswith(stderr)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["convert", "cardan", "1", "2"], "cardan takes 3 numbers (AX AY AZ), got 2"),
        (["convert", "spin", "1"], "unknown rotation type 'spin'"),
        (["convert", "cardan", "1", "2", "x"], "cardan: could not convert string to float"),
        (["convert", "euler", "zyx", "1", "2"], "euler takes 3 numbers"),
        (["convert", "cardan", "1", "2", "3", "--unit", "grad"], "invalid choice: 'grad'"),
        (["rotate", "cardan", "1", "2", "3"], "give the points with --point X Y Z"),
        (["rotate", "cardan", "1", "2", "3", "--points", "/nonexistent.npy"], "--points"),
        (["slerp", "--start", "cardan", "0", "0", "0", "--end", "cardan", "0", "0", "1"],
         "one of the arguments --frames --times is required"),
        (["call", "convert", "/nonexistent.json"], "/nonexistent.json: No such file"),
        (["call", "convert", "x.json", "--get"], "--get sends no request body"),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
        ([], "the following arguments are required: COMMAND"),
    ],
)  # fmt: skip
def test_usage_errors_exit_2(rotation: Any, argv: list[str], message: str) -> None:
    status, out, err = rotation(*argv)
    assert (status, out) == (2, "")
    assert message in err


def test_usage_error_shows_the_subcommands_usage(rotation: Any) -> None:
    _, _, err = rotation("convert", "cardan", "1")
    assert err.startswith("usage: rotation convert")


def test_no_answer_exits_3(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        url = f"http://127.0.0.1:{s.getsockname()[1]}"
        status, out, err = run(["call", "--get", "/healthz", "--url", url], capsys, monkeypatch,
                               "http://127.0.0.1:1")  # fmt: skip
    assert (status, out) == (3, "")
    assert err.startswith(f"rotation: cannot get an answer from {url}: ConnectError")


@pytest.mark.parametrize("command", [None, "convert", "rotate", "slerp", "call"])
def test_help_of_every_command_has_an_example(
    rotation: Any, command: str | None, capsys: pytest.CaptureFixture[str]
) -> None:
    status, out, _ = rotation(*([command] if command else []), "--help")
    assert status == 0
    assert "examples:\n  rotation " + (command or "") in out
    if command in ("convert", "rotate", "slerp"):
        assert "quaternion       W X Y Z" in out  # the argument order of every rotation type


def test_url_and_api_key_from_options_and_environment(
    strict_server: Server, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    argv = ["convert", "cardan", "0", "0", "1", "--to", "quaternion"]
    status, _, err = run(argv, capsys, monkeypatch, strict_server.base)
    assert status == 1 and err.startswith("rotation: 401 ")
    status, out, _ = run([*argv, "--api-key", API_KEY], capsys, monkeypatch, strict_server.base)
    assert status == 0 and "quaternion" in json.loads(out)["rotation"]
    # --url (before or after the command) wins over ROTATION_URL
    for args in (["--url", strict_server.base, *argv], [*argv, "--url", strict_server.base]):
        monkeypatch.setenv("ROTATION_API_KEY", API_KEY)
        monkeypatch.setenv("ROTATION_URL", "http://127.0.0.1:1")
        status = main(args)
        assert status == 0 and "quaternion" in json.loads(capsys.readouterr().out)["rotation"]


def test_the_console_script(server: Server, tmp_path: Path) -> None:
    """The installed `rotation` script: stdin, stdout, stderr and exit status."""
    env = {"ROTATION_URL": server.base, "PATH": "/usr/bin:/bin"}
    body = b'{"rotation": {"type": "cardan", "angles": [0, 0, 1]}, "to": ["quaternion"]}'
    ok = subprocess.run([SCRIPT, "call", "convert"], input=body, env=env, capture_output=True,
                        timeout=60)  # fmt: skip
    assert ok.returncode == 0 and ok.stderr == b""
    assert json.loads(ok.stdout) == raw(server.base, "/v1/convert", json.loads(body))
    bad = subprocess.run([SCRIPT, "call", "convert"], input=b"{", env=env, capture_output=True,
                         timeout=60)  # fmt: skip
    assert (bad.returncode, bad.stdout) == (1, b"")
    assert bad.stderr.startswith(b"rotation: 400 Malformed JSON: ")
    usage = subprocess.run([SCRIPT, "convert"], env=env, capture_output=True, timeout=60)
    assert usage.returncode == 2 and b"usage: rotation convert" in usage.stderr
    module = subprocess.run([sys.executable, "-m", "rotation_client", "--version"], env=env,
                            capture_output=True, timeout=60)  # fmt: skip
    assert module.returncode == 0 and module.stdout.startswith(b"rotation 0.")


def test_negative_numbers_in_scientific_notation_after_double_dash(
    server: Server, rotation: Any
) -> None:
    status, out, _ = rotation("convert", "--to", "quaternion", "--", "cardan", "1", "2", "-1e-3")
    assert status == 0
    assert json.loads(out) == raw(
        server.base,
        "/v1/convert",
        {"rotation": {"type": "cardan", "angles": [1, 2, -1e-3]}, "to": ["quaternion"]},
    )
