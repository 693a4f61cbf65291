"""A real headless Chromium (Debian's chromium and chromium-driver, driven by Selenium) against a
real server. The packages are installed with apt-get when they are missing and this process may
(root, apt-get present); otherwise the browser tests skip, saying why.

Set ROTATION_SCREENSHOTS to a folder (e.g. docs/images) to keep the run's screenshots there."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import pytest
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.chrome.webdriver import WebDriver
from selenium.webdriver.support.ui import WebDriverWait

from ..servers import Server, serve

PACKAGES = ("chromium", "chromium-driver")
FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-default-apps", "--disable-extensions", "--hide-scrollbars",
    # WebGL without a GPU: ANGLE on SwiftShader, the software renderer Chromium ships
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
)  # fmt: skip
TIMEOUT = 20  # seconds any page or condition may take


def find() -> tuple[str, str] | None:
    chromium, driver = shutil.which("chromium"), shutil.which("chromedriver")
    return (chromium, driver) if chromium and driver else None


def install() -> str | None:
    """Install the Debian packages; None on success, else why not."""
    if os.geteuid() != 0 or not shutil.which("apt-get"):
        return "chromium/chromedriver missing (apt-get install chromium chromium-driver as root)"
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    update = ["apt-get", "update", "-qq"]
    for command in (
        update,
        ["apt-get", "install", "-y", "-qq", "--no-install-recommends", *PACKAGES],
    ):
        try:
            run = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
        except subprocess.TimeoutExpired:
            return f"{' '.join(command)} did not finish in 10 minutes"
        if run.returncode != 0:
            return f"{' '.join(command)} failed: {run.stderr.strip()[-300:]}"
    return None


@pytest.fixture(scope="session")
def chromium() -> tuple[str, str]:
    paths = find()
    if paths is None:
        why = install()
        paths = find()
        if paths is None:
            pytest.skip(why or "chromium/chromedriver not found after installing them")
    return paths


@pytest.fixture(scope="session")
def server() -> Iterator[Server]:
    with serve() as running:
        yield running


@pytest.fixture(scope="session")
def screenshots(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = os.environ.get("ROTATION_SCREENSHOTS")
    path = Path(folder) if folder else tmp_path_factory.mktemp("screenshots")
    path.mkdir(parents=True, exist_ok=True)
    return path


@pytest.fixture(scope="session")
def driver(
    chromium: tuple[str, str], tmp_path_factory: pytest.TempPathFactory
) -> Iterator[WebDriver]:
    options = webdriver.ChromeOptions()
    options.binary_location = chromium[0]
    for flag in FLAGS:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    # the driver is given: Selenium Manager (which would download one) is never asked
    browser = webdriver.Chrome(options=options, service=Service(chromium[1]))
    browser.set_page_load_timeout(TIMEOUT)
    browser.set_script_timeout(TIMEOUT)
    try:
        yield browser
    finally:
        browser.quit()


@dataclass
class Loaded:
    """What a page did while it loaded: its console messages and the URLs it requested."""

    console: list[dict[str, Any]]
    requests: list[str]

    def errors(self) -> list[str]:
        return [e["message"] for e in self.console if e["level"] == "SEVERE"]

    def foreign(self, server: Server) -> list[str]:
        """Requests to anywhere but the server (data: and blob: URLs are the page's own)."""
        here = urlsplit(server.base).netloc
        return [
            url
            for url in self.requests
            if urlsplit(url).scheme not in ("data", "blob", "chrome", "about", "devtools")
            and urlsplit(url).netloc != here
        ]


def viewport(driver: WebDriver, width: int, height: int, mobile: bool = False) -> None:
    """The page's viewport in CSS pixels (the window's size would include its frame)."""
    driver.execute_cdp_cmd(
        "Emulation.setDeviceMetricsOverride",
        {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": mobile},
    )


def logs(driver: WebDriver, kind: str) -> list[dict[str, Any]]:
    entries: list[dict[str, Any]] = driver.get_log(kind)  # type: ignore[no-untyped-call]
    return entries


def drain(driver: WebDriver) -> Loaded:
    """The console messages and requested URLs since the last call."""
    requests = []
    for entry in logs(driver, "performance"):
        message = json.loads(entry["message"])["message"]
        if message["method"] == "Network.requestWillBeSent":
            requests.append(message["params"]["request"]["url"])
    return Loaded(logs(driver, "browser"), requests)


def load(driver: WebDriver, url: str, ready: str) -> Loaded:
    """Open ``url`` and wait until the JavaScript expression ``ready`` is true."""
    drain(driver)
    driver.get(url)
    WebDriverWait(driver, TIMEOUT).until(lambda d: d.execute_script(f"return Boolean({ready})"))
    return drain(driver)
