"""The console's page in a real browser: headless Chromium driven by
Selenium loads it, starts a trial, sees the state go Non-Resisting ->
Resisting and the force plot move, stops it, sees the trial in the list and
downloads its CSV. Screenshots of the running page (1280x800) go to
$GPT_TEST_OUTPUT."""
import os
import pathlib
import shutil
import time

import pytest

from conftest import headless_chromium


@pytest.fixture(scope="module")
def browser():
    out = pathlib.Path(os.environ["GPT_TEST_OUTPUT"])
    shutil.rmtree(out, ignore_errors=True)
    (out / "downloads").mkdir(parents=True)
    d, profile = headless_chromium(downloads=out / "downloads")
    yield d, out
    d.quit()
    shutil.rmtree(profile, ignore_errors=True)


def wait_for(fn, timeout_s, what, detail=None):
    t_end = time.monotonic() + timeout_s
    last = None
    while time.monotonic() < t_end:
        last = fn()
        if last:
            return last
        time.sleep(0.05)
    more = f"; {detail()}" if detail else ""
    pytest.fail(f"timed out after {timeout_s} s waiting for {what} (last: {last!r}){more}")


def test_trial_from_the_page(browser, console, daemon):
    from selenium.webdriver.common.by import By
    d, out = browser
    d.get(console.url)
    js = lambda expr: d.execute_script("return " + expr)
    assert d.title == "GPT console"
    assert js("window.innerWidth") == 1280 and js("window.innerHeight") == 800

    start = d.find_element(By.ID, "btn-start")
    stop = d.find_element(By.ID, "btn-stop")
    wait_for(lambda: js("document.body.dataset.state") == "Idle", 20, "the page to show Idle")
    wait_for(lambda: start.is_enabled(), 5, "Start to be enabled in Idle")
    assert not stop.is_enabled(), "Stop must be disabled in Idle (Fig. 3.6)"
    assert not d.find_element(By.ID, "btn-manual-stop").is_enabled()
    assert d.find_element(By.ID, "state").text == "IDLE"

    # Keyboard: Tab alone reaches the subject field and the Start button.
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.common.action_chains import ActionChains
    reached = set()
    for _ in range(30):
        ActionChains(d).send_keys(Keys.TAB).perform()
        reached.add(js("document.activeElement.id"))
    assert {"subject", "percent", "baseline", "btn-start"} <= reached, reached

    subject = d.find_element(By.ID, "subject")
    subject.clear()
    subject.send_keys("7")
    start.click()
    wait_for(lambda: "Start: accepted" in d.find_element(By.ID, "result").text, 10, "Start accepted on the page")
    # Every state the page showed, in order (window.gptConsole.statesSeen): polling
    # the page from here could miss a short Resisting on a loaded machine.
    def went_non_resisting_to_resisting():
        seen = js("window.gptConsole.statesSeen")
        return "NonResisting" in seen and "Resisting" in seen[seen.index("NonResisting"):]
    wait_for(went_non_resisting_to_resisting, 30, "the page to show Non-Resisting, then Resisting",
             lambda: f"page states {js('window.gptConsole.statesSeen')}, console status {console.status()}")
    wait_for(lambda: stop.is_enabled(), 5, "Stop to be enabled while walking")
    assert not start.is_enabled() and not d.find_element(By.ID, "btn-reel").is_enabled()

    # The force plot moves: points arrive and both curves leave zero.
    t0 = js("window.gptConsole.plotLastT")
    wait_for(lambda: js("window.gptConsole.plotMax")[0] > 50, 10, "the intended force to reach 56 N on the plot")
    wait_for(lambda: js("window.gptConsole.plotMax")[1] > 10, 10, "the measured force to rise on the plot")
    wait_for(lambda: js("window.gptConsole.plotLastT") > t0 + 1.0, 10, "the plot to scroll by 1 s of daemon time")
    assert min(js("window.gptConsole.plotPoints")) > 100
    assert d.find_element(By.ID, "trial").text != "–"
    assert d.find_element(By.ID, "subject-now").text == "7"
    # The screenshot shows the page while it resists, if that is caught within 10 s.
    t_end = time.monotonic() + 10
    while time.monotonic() < t_end and js("document.body.dataset.state") != "Resisting":
        time.sleep(0.02)
    d.save_screenshot(str(out / "console-running.png"))

    stop.click()
    wait_for(lambda: js("document.body.dataset.state") == "Idle", 10, "Idle after Stop")
    link = wait_for(lambda: (d.find_elements(By.CSS_SELECTOR, "#trials a.dl-csv") or [None])[0], 15,
                    "the trial's CSV link in the list")
    row = link.find_element(By.XPATH, "./ancestor::tr")
    assert "saved" in row.text
    name = link.get_attribute("download")
    assert name.startswith("trial-") and name.endswith(".csv"), name
    d.save_screenshot(str(out / "console-after-stop.png"))

    link.click()
    target = out / "downloads" / name
    wait_for(lambda: target.exists() and not (out / "downloads" / (name + ".crdownload")).exists(), 15,
             f"the download of {name}")
    on_disk = daemon["record_dir"] / name
    assert target.read_bytes() == on_disk.read_bytes()
    assert target.read_text().splitlines()[0].startswith("t_s,state,")
    yml = (daemon["record_dir"] / name.replace(".csv", ".yaml")).read_text()
    assert "subject: 7" in yml, yml[:400]

    # A tablet held upright: the columns stack, nothing runs off the side.
    d.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                      {"width": 800, "height": 1280, "deviceScaleFactor": 1, "mobile": False})
    time.sleep(0.5)
    assert js("document.documentElement.scrollWidth") <= 800
    d.save_screenshot(str(out / "console-tablet.png"))
