"""colorvol view's page in a real browser: Debian's chromium, headless, driven by Selenium through
chromium-driver. The page loads, its first frame appears, a new transfer function and a drag change
the picture, the copied command writes the PNG the page shows, and Save downloads it."""

import base64
import io
import os
import shutil
import time

import numpy as np
import pytest
from PIL import Image

from conftest import head_stack, run_command

# python3-selenium (scripts/install-deps.sh): missing, the test fails rather than skips.
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select, WebDriverWait


@pytest.fixture
def browser(tmp_path):
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver")
    assert chromium and driver_path, "chromium and chromium-driver are needed (scripts/install-deps.sh)"
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1280,820", "--force-device-scale-factor=1", "--no-first-run",
                     "--user-data-dir=%s" % (tmp_path / "profile")):
        options.add_argument(argument)
    driver = webdriver.Chrome(service=Service(driver_path), options=options)
    driver.set_script_timeout(120)
    yield driver
    driver.quit()


def frames(driver):
    return driver.execute_script("return window.colorvolView ? window.colorvolView.shown.fullFrames : 0")


def wait_for_full_frame(driver, after):
    WebDriverWait(driver, 120, poll_frequency=0.1).until(lambda d: frames(d) > after)
    # No request in flight any more: the frame shown is the last full one.
    time.sleep(0.3)
    return frames(driver)


def screenshot(driver):
    png = driver.find_element(By.ID, "viewport").screenshot_as_png
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def shown_png(driver):
    """The bytes of the full-quality frame the page shows (its Blob, read in the page)."""
    data = driver.execute_async_script("""
        const done = arguments[arguments.length - 1];
        const reader = new FileReader();
        reader.onload = () => done(reader.result.split(',')[1]);
        reader.readAsDataURL(window.colorvolView.shown.fullBlob);""")
    return base64.b64decode(data)


def not_blank(image):
    lit = (image.max(axis=2) > 24).mean()
    return 0.05 < lit < 0.98 and image.std() > 10


def test_page_explores_the_volume(start_server, browser, tmp_path):
    head = head_stack()
    args = (head if head else ["phantom:128x112x64"]) + ["--tf", "luv-dot18"]
    server = start_server(*args)
    browser.get(server.url)
    n = wait_for_full_frame(browser, 0)
    first = screenshot(browser)
    assert not_blank(first), "the first frame is blank"
    # Everything the page loaded came from the server.
    urls = browser.execute_script("return performance.getEntriesByType('resource').map(e => e.name)")
    assert urls and all(u.startswith(server.url) or u.startswith("blob:") for u in urls), urls
    out = os.environ.get("COLORVOL_TEST_OUTPUT_DIR")
    if out:
        browser.save_screenshot(os.path.join(out, "colorvol-view-page.png"))

    # Another transfer function: another picture.
    Select(browser.find_element(By.ID, "tf")).select_by_value("L")
    n = wait_for_full_frame(browser, n)
    second = screenshot(browser)
    if out:
        Image.fromarray(second.astype(np.uint8)).save(os.path.join(out, "colorvol-view-tf.png"))
    assert not_blank(second) and np.abs(second - first).mean() > 2.0
    assert browser.execute_script("return window.colorvolView.state.tf") == "L"

    # A drag rotates: coarse frames while it moves, a full one when it stops.
    before = browser.execute_script("return window.colorvolView.state.view.slice()")
    viewport = browser.find_element(By.ID, "viewport")
    coarse_before = browser.execute_script("return window.colorvolView.shown.frames")
    chain = ActionChains(browser).move_to_element(viewport).click_and_hold()
    for _ in range(8):
        chain = chain.move_by_offset(25, 6).pause(0.05)
    chain.release().perform()
    n = wait_for_full_frame(browser, n)
    after = browser.execute_script("return window.colorvolView.state.view")
    assert np.degrees(np.arccos(np.clip(np.dot(before, after), -1, 1))) > 20
    assert browser.execute_script("return window.colorvolView.shown.frames") - coarse_before >= 2
    third = screenshot(browser)
    if out:
        Image.fromarray(third.astype(np.uint8)).save(os.path.join(out, "colorvol-view-dragged.png"))
    assert not_blank(third) and np.abs(third - second).mean() > 2.0

    # A cut-away plane along the view.
    browser.find_element(By.ID, "clip").click()
    n = wait_for_full_frame(browser, n)
    assert "clip=" in browser.execute_script("return window.colorvolView.shown.fullQuery")
    fourth = screenshot(browser)
    if out:
        browser.save_screenshot(os.path.join(out, "colorvol-view-page-cut.png"))
    assert np.abs(fourth - third).mean() > 1.0

    # The copied command writes the PNG the page shows, byte for byte.
    browser.find_element(By.ID, "copy").click()
    WebDriverWait(browser, 30).until(lambda d: d.find_element(By.ID, "command").get_attribute("value"))
    line = browser.find_element(By.ID, "command").get_attribute("value")
    assert line.startswith("colorvol render ") and "--clip" in line and "--tf L " in line
    page_png = shown_png(browser)
    assert run_command(line, tmp_path) == page_png
    shown = np.asarray(Image.open(io.BytesIO(page_png)))
    assert shown.shape[2] == 4 and shown[..., 3].max() == 255

    # Save downloads that PNG.
    downloads = tmp_path / "downloads"
    downloads.mkdir()
    browser.execute_cdp_cmd("Page.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(downloads)})
    browser.find_element(By.ID, "save").click()
    saved = downloads / "colorvol-view.png"
    WebDriverWait(browser, 30).until(lambda d: saved.exists() and saved.stat().st_size == len(page_png))
    assert saved.read_bytes() == page_png

    # The README's picture of the page (docs/view.png): eq. 18, cut away along an oblique view.
    if out and head:
        Select(browser.find_element(By.ID, "tf")).select_by_value("luv-dot18")
        n = wait_for_full_frame(browser, n)
        browser.execute_script("""
            Object.assign(window.colorvolView.state, {view: [-0.62, 0.55, -0.56], up: [-0.35, 0.45, 0.82],
                                                      zoom: 1.45, clipOffset: -0.1});
            document.getElementById('controls').scrollTop = 0;
            window.colorvolView.render();""")
        wait_for_full_frame(browser, n)
        browser.save_screenshot(os.path.join(out, "colorvol-view-readme.png"))


def test_page_reports_a_refused_parameter(start_server, browser):
    server = start_server("phantom:64x64x32")
    browser.get(server.url)
    n = wait_for_full_frame(browser, 0)
    exponent = browser.find_element(By.ID, "sample-distance")
    exponent.clear()
    exponent.send_keys("0.0000001\n")
    WebDriverWait(browser, 30).until(lambda d: d.execute_script("return window.colorvolView.shown.errors") > 0)
    status = browser.find_element(By.ID, "status")
    assert "SampleDistance" in status.text and "error" in status.get_attribute("class")
    assert frames(browser) == n and server.alive()
