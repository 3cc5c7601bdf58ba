import shutil
from fractions import Fraction

import pytest

from gatherlab.geometry.kernel import ExactKernel, FloatKernel


@pytest.fixture(params=["exact", "float"])
def kernel(request):
    """Every geometry test runs under both kernels."""
    return ExactKernel() if request.param == "exact" else FloatKernel(1e-9)


def F(*xs):
    return tuple(Fraction(x) for x in xs)


@pytest.fixture(scope="module")
def browser():
    """Headless Chromium through Selenium (Debian's chromium and chromium-driver: scripts/system-deps), one per
    test module: the player's and the lab's browser tests."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    driver_path = shutil.which("chromedriver")
    assert driver_path and shutil.which("chromium"), "chromium and chromedriver are missing: scripts/system-deps"
    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium")
    # (without the background-networking flags Chromium keeps calling hosts this closed network refuses)
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1300,1000", "--disable-dev-shm-usage",
              "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"):
        options.add_argument(a)
    d = webdriver.Chrome(service=Service(driver_path), options=options)
    yield d
    d.quit()
