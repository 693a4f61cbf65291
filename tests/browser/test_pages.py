"""/docs, /redoc and /playground in a real headless Chromium: they render, log no console
errors, request nothing from another host, and the playground shows and updates the service's
answers, places problems at their fields, and draws a WebGL view."""

from __future__ import annotations

import contextlib
import io
import subprocess
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import pytest
from selenium.common.exceptions import NoAlertPresentException
from selenium.webdriver.chrome.webdriver import WebDriver
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.remote.webelement import WebElement
from selenium.webdriver.support.ui import Select, WebDriverWait

from ..helpers import rotation_distance
from ..servers import Server, serve
from .conftest import TIMEOUT, Loaded, drain, load, viewport

#: the playground's first conversion (its defaults)
DEFAULT = {
    "preset": "dxlib",
    "unit": "deg",
    "rotation": {"type": "cardan", "angles": [10, 20, 30]},
    "euler": {"sequence": "zyx", "frame": "intrinsic"},
}
READY = "document.body.dataset.ready === 'true'"
#: the canvas, copied onto a 2-D canvas: how many colours it has, and the share of pixels that
#: differ from the corner's (the background)
CANVAS_PIXELS = """
const canvas = document.getElementById("canvas");
const copy = document.createElement("canvas");
copy.width = canvas.width; copy.height = canvas.height;
const ctx = copy.getContext("2d");
ctx.drawImage(canvas, 0, 0);
const data = ctx.getImageData(0, 0, copy.width, copy.height).data;
const colours = new Set();
let differ = 0, seen = 0;
for (let i = 0; i < data.length; i += 4 * 5) {
  seen++;
  colours.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
  const d = Math.abs(data[i] - data[0]) + Math.abs(data[i + 1] - data[1])
    + Math.abs(data[i + 2] - data[2]);
  if (d > 40) differ++;
}
return [canvas.getContext("webgl2") !== null, colours.size, differ / seen, data.join(",").length];
"""


def clean(loaded: Loaded, server: Server, allowed: tuple[str, ...] = ()) -> None:
    """No console errors (but ``allowed`` ones) and no request to another host."""
    errors = [e for e in loaded.errors() if not any(a in e for a in allowed)]
    assert errors == []
    assert loaded.foreign(server) == []
    assert any(url.startswith(server.base) for url in loaded.requests)


def css(driver: WebDriver, selector: str) -> WebElement:
    return driver.find_element(By.CSS_SELECTOR, selector)


def values(driver: WebDriver, form: str) -> list[float]:
    inputs = driver.find_elements(By.CSS_SELECTOR, f'.form[data-form="{form}"] input[inputmode]')
    return [float(el.get_property("value")) for el in inputs]  # type: ignore[arg-type]


def answer(server: Server, request: dict[str, Any]) -> dict[str, Any]:
    r = httpx.post(f"{server.base}/v1/convert", json=request, timeout=10)
    assert r.status_code == 200, r.text
    out: dict[str, Any] = r.json()["rotation"]
    return out


def shown_quaternion(driver: WebDriver) -> list[float]:
    return values(driver, "quaternion")


def conversions(driver: WebDriver) -> int:
    return int(driver.execute_script("return Number(document.body.dataset.conversions || 0)"))


def retype(field: WebElement, text: str) -> None:
    field.send_keys(Keys.CONTROL, "a")
    field.send_keys(text)


def wait(driver: WebDriver, condition: str) -> None:
    WebDriverWait(driver, TIMEOUT).until(lambda d: d.execute_script(f"return Boolean({condition})"))


def no_presets_route(server: Server) -> tuple[str, ...]:
    """The console error a 404 for GET /v1/presets logs, on a server without that route (the
    playground asks for it and falls back to the five presets every server has)."""
    if httpx.get(f"{server.base}/v1/presets", timeout=10).status_code == 404:
        return ("/v1/presets - Failed to load resource: the server responded with a status of 404",)
    return ()


@pytest.fixture
def playground(driver: WebDriver, server: Server) -> Loaded:
    viewport(driver, 1280, 800)
    return load(driver, f"{server.base}/playground", READY)


def test_swagger_ui_renders_offline(driver: WebDriver, server: Server, screenshots: Path) -> None:
    viewport(driver, 1280, 800)
    loaded = load(driver, f"{server.base}/docs",
                  "document.querySelectorAll('.swagger-ui .opblock').length >= 10")  # fmt: skip
    clean(loaded, server)
    text = css(driver, "body").text
    assert "Rotation service" in text and "/v1/convert" in text and "/v1/trajectory" in text
    driver.save_screenshot(str(screenshots / "docs.png"))


def test_redoc_renders_offline(driver: WebDriver, server: Server) -> None:
    viewport(driver, 1280, 800)
    loaded = load(driver, f"{server.base}/redoc",
                  "document.querySelectorAll('[data-section-id]').length >= 10")  # fmt: skip
    clean(loaded, server)
    assert "Convert rotations between representations" in css(driver, "body").text


def test_playground_shows_the_services_answer(
    driver: WebDriver, server: Server, playground: Loaded, screenshots: Path
) -> None:
    clean(playground, server, no_presets_route(server))
    expected = answer(server, DEFAULT)
    q = expected["quaternion"]
    assert shown_quaternion(driver) == pytest.approx([q["w"], q["x"], q["y"], q["z"]], abs=1e-6)
    assert values(driver, "matrix") == pytest.approx(np.ravel(expected["matrix"]), abs=1e-6)
    assert values(driver, "euler") == pytest.approx(expected["euler"]["angles"], abs=1e-6)
    assert values(driver, "cardan") == [10, 20, 30]  # the input, as typed
    assert "preset dxlib · row vectors · axes RUF · degrees" in css(driver, "#resolved").text
    # the view's own request (the rotation re-expressed in three.js's axes) worked too
    assert css(driver, "#view-caption").text.startswith("World axes x, y, z: RUF (x right")
    assert "failed" not in css(driver, "#status").text
    driver.save_screenshot(str(screenshots / "playground.png"))


def test_playground_updates_when_an_input_changes(driver: WebDriver, playground: Loaded,
                                                  server: Server) -> None:  # fmt: skip
    before = conversions(driver)
    retype(css(driver, '.form[data-form="cardan"] [data-loc="angles.0"]'), "45")
    WebDriverWait(driver, TIMEOUT).until(lambda d: conversions(d) > before)
    expected = answer(server, {**DEFAULT, "rotation": {"type": "cardan", "angles": [45, 20, 30]}})
    q = expected["quaternion"]
    assert shown_quaternion(driver) == pytest.approx([q["w"], q["x"], q["y"], q["z"]], abs=1e-6)
    # and the other way: the quaternion as the input, the Cardan angles as the answer
    before = conversions(driver)
    for name, value in zip("wxyz", ("1", "0", "0", "1"), strict=True):
        retype(css(driver, f'.form[data-form="quaternion"] [data-loc="{name}"]'), value)
    WebDriverWait(driver, TIMEOUT).until(
        lambda d: conversions(d) > before and values(d, "cardan") == pytest.approx([0, 0, 90])
    )
    assert "input" in css(driver, '.form[data-form="quaternion"] legend').text


def test_a_zero_quaternion_is_shown_at_the_quaternion(
    driver: WebDriver, playground: Loaded
) -> None:
    for name in "wxyz":
        retype(css(driver, f'.form[data-form="quaternion"] [data-loc="{name}"]'), "0")
    line = css(driver, '.form[data-form="quaternion"] .error')
    WebDriverWait(driver, TIMEOUT).until(lambda d: "zero length" in line.text)
    assert line.is_displayed()
    assert "422" in css(driver, "#status").text
    for other in ("cardan", "matrix"):
        assert css(driver, f'.form[data-form="{other}"] .error').text == ""
    with pytest.raises(NoAlertPresentException):
        driver.switch_to.alert.text  # noqa: B018 (never an alert box)


def test_an_invalid_number_is_shown_at_its_field(driver: WebDriver, playground: Loaded) -> None:
    field = css(driver, '.form[data-form="cardan"] [data-loc="angles.1"]')
    retype(field, "abc")
    line = css(driver, '.form[data-form="cardan"] .error')
    WebDriverWait(driver, TIMEOUT).until(lambda d: "number" in line.text)
    assert field.get_attribute("aria-invalid") == "true"
    assert line.text.startswith("y:")


def test_the_view_is_a_non_blank_webgl_canvas(driver: WebDriver, playground: Loaded) -> None:
    webgl, colours, covered, _ = driver.execute_script(CANVAS_PIXELS)
    assert webgl
    assert colours > 50  # a shaded model, axes, labels, a grid
    assert 0.03 < covered < 0.9


def test_the_view_turns_with_the_keyboard(driver: WebDriver, playground: Loaded) -> None:
    before = driver.execute_script(CANVAS_PIXELS)
    driver.execute_script("document.getElementById('canvas').focus()")
    ActionChains(driver).send_keys(Keys.ARROW_LEFT, Keys.ARROW_LEFT).perform()
    assert driver.execute_script(CANVAS_PIXELS) != before
    step = css(driver, '[data-step="1"]')
    driver.execute_script("arguments[0].focus()", step)
    ActionChains(driver).send_keys(Keys.ENTER).perform()
    assert css(driver, "#step-text").text.startswith("Turn 1 of 3: 30 deg about the model's own z′")


def test_gimbal_lock_is_shown(driver: WebDriver, playground: Loaded) -> None:
    before = conversions(driver)
    retype(css(driver, '.form[data-form="cardan"] [data-loc="angles.1"]'), "90")
    WebDriverWait(driver, TIMEOUT).until(lambda d: conversions(d) > before)
    wait(driver, "!document.getElementById('gimbal-banner').hidden")
    assert css(driver, '.form[data-form="cardan"] .gimbal').is_displayed()
    assert "Gimbal lock" in css(driver, "#gimbal-banner").text


def test_slerp_keyframes_and_figure_1(
    driver: WebDriver, server: Server, playground: Loaded, screenshots: Path
) -> None:
    css(driver, "#slerp-play").click()
    wait(driver, "document.getElementById('player-text').textContent.includes('slerp: frame')")
    css(driver, "#keyframes-play").click()
    wait(driver, "document.getElementById('player-text').textContent.includes('spline: time')")
    css(driver, "#trajectory-draw").click()
    wait(driver, "document.getElementById('trajectory-svg').naturalWidth > 0")
    driver.execute_script("document.getElementById('view').scrollIntoView()")
    driver.save_screenshot(str(screenshots / "playground-figure-1.png"))
    clean(load(driver, f"{server.base}/playground", READY), server, no_presets_route(server))


def snippet(driver: WebDriver, kind: str) -> str:
    css(driver, f'[data-snippet="{kind}"]').click()
    return css(driver, "#snippet").text


def test_copy_as_curl_and_scipy_give_the_same_rotation(
    driver: WebDriver, server: Server, playground: Loaded
) -> None:
    """The snippets really run: curl gives the page's answer, scipy the same rotation, also
    with a matrix in row vectors and a change of handedness on the way out."""
    before = conversions(driver)
    Select(css(driver, "#output_handedness")).select_by_value("right")
    for i, v in enumerate(("0", "1", "0", "-1", "0", "0", "0", "0", "1")):
        retype(css(driver, f'.form[data-form="matrix"] [data-loc="matrix.{i // 3}.{i % 3}"]'), v)
    # row vectors: (1, 0, 0) M = (0, 1, 0), a quarter turn about z; the z mirror keeps its angle
    WebDriverWait(driver, TIMEOUT).until(
        lambda d: (
            conversions(d) > before
            and "input" in css(d, '.form[data-form="matrix"] legend').text
            and values(d, "cardan") == pytest.approx([0, 0, 90])
        )
    )
    answer_text = css(driver, "#answer").get_attribute("textContent") or ""
    shown = httpx.Response(200, content=answer_text).json()
    q = shown["rotation"]["quaternion"]
    run = subprocess.run(["sh", "-c", snippet(driver, "curl")], capture_output=True, text=True,
                         timeout=30)  # fmt: skip
    assert httpx.Response(200, content=run.stdout).json() == shown
    code = snippet(driver, "scipy")
    assert "P = np.array" in code and ".T)" in code  # the mirror, and the row convention
    scope: dict[str, Any] = {}
    with contextlib.redirect_stdout(io.StringIO()):
        exec(code, scope)
    got = scope["r"].as_quat(scalar_first=True)
    assert rotation_distance(got, np.array([q["w"], q["x"], q["y"], q["z"]])) < 1e-12


def test_copy_as_python_client(driver: WebDriver, server: Server, playground: Loaded) -> None:
    code = snippet(driver, "client")
    assert code.startswith("from rotation_client import Client")
    pytest.importorskip("rotation_client", reason="the rotation_client package (issue 13) is "
                        "not installed here, so its snippet cannot be run")  # fmt: skip
    scope: dict[str, Any] = {}
    with contextlib.redirect_stdout(io.StringIO()):
        exec(code, scope)
    q = answer(server, DEFAULT)["quaternion"]
    got = scope["answer"]["rotation"]["quaternion"]
    assert got == pytest.approx(q, abs=1e-12)


@pytest.mark.parametrize(("width", "height", "mobile"), [(1280, 800, False), (390, 844, True)])
def test_readable_without_sideways_scrolling(
    driver: WebDriver, server: Server, screenshots: Path, width: int, height: int, mobile: bool
) -> None:
    viewport(driver, width, height, mobile)
    load(driver, f"{server.base}/playground", READY)
    assert driver.execute_script("return document.documentElement.scrollWidth") <= width
    size = driver.execute_script(
        "return parseFloat(getComputedStyle(document.querySelector('.form input')).fontSize)"
    )
    assert size >= 12
    if mobile:
        driver.save_screenshot(str(screenshots / "playground-phone.png"))


def test_with_api_keys_the_page_loads_and_asks_for_one(driver: WebDriver) -> None:
    """The page and every file it loads are open; its API calls need the key, and the 401 is
    shown at the page's key field until one is typed."""
    key = "playground-key-" + "k" * 16
    with serve(api_keys=key) as keyed:
        viewport(driver, 1280, 800)
        drain(driver)
        driver.get(f"{keyed.base}/playground")
        line = css(driver, "#conventions .error")
        WebDriverWait(driver, TIMEOUT).until(lambda d: "API key" in line.text)
        assert css(driver, "#api-key").get_attribute("aria-invalid") == "true"
        before = conversions(driver)
        css(driver, "#api-key").send_keys(key)
        WebDriverWait(driver, TIMEOUT).until(lambda d: conversions(d) > before)
        assert line.text == ""
        assert "X-API-Key: $ROTATION_API_KEY" in snippet(driver, "curl")
        loaded = drain(driver)
        assert loaded.foreign(keyed) == []
        failed = [e for e in loaded.errors() if "status of 401" not in e and "/v1/presets" not in e]
        assert failed == []  # only the calls made before the key was typed
