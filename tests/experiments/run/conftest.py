"""A two-AUV run folder over the lossy 200 bps channel (made once per session with the
command line, replay page included), and the system's Chromium driven by Selenium."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def protocol_run(tmp_path_factory) -> Path:
    """tests/scenarios/two_auv_protocol_ido.yaml run by ``cslam-sim run``: 10 messages
    offered, 4 lost, 3 inter-vehicle closures accepted (seed 3), about 15 s."""
    from cslam_sim.cli import main

    scenario = yaml.safe_load((ROOT / "tests" / "scenarios" / "two_auv_protocol_ido.yaml").read_text())
    scenario.pop("expect")
    base = tmp_path_factory.mktemp("replay")
    (base / "s.yaml").write_text(yaml.safe_dump(scenario))
    out = base / "run"
    assert main(["run", str(base / "s.yaml"), "--out", str(out), "--quiet", "--no-figures"]) == 0
    return out


def _system_browser() -> tuple[str | None, str | None]:
    names = ("chromium", "chromium-browser", "google-chrome")
    browser = next((p for p in map(shutil.which, names) if p), None)
    return browser, shutil.which("chromedriver")


@pytest.fixture(scope="session")
def chromium():
    """Headless Chromium from the system's packages (Debian: ``chromium``,
    ``chromium-driver``; .ci/run installs them). Missing: a failure in CI, a skip elsewhere."""
    webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed (pip install -e '.[test]')")
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    browser, driver_path = _system_browser()
    if browser is None or driver_path is None:
        msg = ("no system Chromium with chromedriver: install them (Debian/Ubuntu: "
               "apt-get install chromium chromium-driver) to run the replay page's browser tests")
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)
    opts = Options()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1200,1000"):
        opts.add_argument(arg)
    opts.binary_location = browser
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    driver = webdriver.Chrome(service=Service(driver_path), options=opts)
    try:
        yield driver
    finally:
        driver.quit()
