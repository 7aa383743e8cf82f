"""The login form of a remote gpt-console in headless Chromium (Selenium):
over HTTPS (the test's self-signed certificate, accepted for this browser
only), the page shows the login form first, a wrong password keeps it with
the reason, the keyboard alone logs in (Tab, Enter), the console then shows
the operator and the daemon's state over wss, Start sends a command the
daemon acknowledges from the operator's own identity, and Log out brings the
form back. Screenshots go to $GPT_TEST_OUTPUT."""
import os
import pathlib
import shutil
import time

import pytest

# The secured daemon and the remote console of test_console_remote.py.
from test_console_remote import PASSWORDS, material, remote, tmp  # noqa: F401 (fixtures)

from conftest import headless_chromium  # noqa: E402


@pytest.fixture(scope="module")
def browser():
    out = pathlib.Path(os.environ["GPT_TEST_OUTPUT"])
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    # the test's self-signed certificate; no proxy for the non-loopback address
    d, profile = headless_chromium(extra_args=["--no-proxy-server"], insecure_certs=True)
    yield d, out
    d.quit()
    shutil.rmtree(profile, ignore_errors=True)


def wait_for(fn, timeout_s, what):
    """fn() true within timeout_s; while the page reloads (login, logout) the
    driver's look-ups fail, which counts as not yet."""
    from selenium.common.exceptions import WebDriverException
    t_end = time.monotonic() + timeout_s
    last = None
    while time.monotonic() < t_end:
        try:
            last = fn()
        except WebDriverException as e:
            last = f"({type(e).__name__})"
        else:
            if last:
                return last
        time.sleep(0.05)
    pytest.fail(f"timed out after {timeout_s} s waiting for {what} (last: {last!r})")


def test_login_form_keyboard_login_command_and_logout(browser, remote):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    d, out = browser
    url = f"https://{remote.addr}:{remote.port}/"
    d.get(url)
    js = lambda expr: d.execute_script("return " + expr)
    login = d.find_element(By.ID, "login")
    wait_for(lambda: login.is_displayed(), 10, "the login form")
    assert not d.find_element(By.ID, "main").is_displayed(), "the console must stay hidden before login"
    assert js("document.activeElement.id") == "login-name", "the name field must have the focus"

    # A wrong password: the form stays, with the reason.
    ActionChains(d).send_keys("alice").send_keys(Keys.TAB).send_keys("wrong").send_keys(Keys.ENTER).perform()
    res = d.find_element(By.ID, "login-result")
    wait_for(lambda: "wrong name or password" in res.text, 10, "the refusal under the form")
    assert login.is_displayed()
    d.save_screenshot(str(out / "login-refused.png"))

    # Keyboard only: the focus is back on the password field; type it and press Enter.
    assert js("document.activeElement.id") == "login-password"
    ActionChains(d).send_keys(PASSWORDS["alice"]).send_keys(Keys.ENTER).perform()
    wait_for(lambda: d.find_element(By.ID, "main").is_displayed() and d.find_element(By.ID, "who").is_displayed(), 15,
             "the console after login")
    assert not d.find_element(By.ID, "login").is_displayed()
    assert d.find_element(By.ID, "who-name").text == "alice (alice-pc)"
    # The daemon's state arrives (status and the wss stream).
    wait_for(lambda: js("document.body.dataset.state") == "Idle", 30, "the page to show Idle")
    start = d.find_element(By.ID, "btn-start")
    wait_for(lambda: start.is_enabled(), 10, "Start enabled in Idle")
    start.click()
    result = d.find_element(By.ID, "result")
    wait_for(lambda: "Start: accepted" in result.text, 15, "Start accepted")
    wait_for(lambda: js("document.body.dataset.state") in ("NonResisting", "Resisting", "ResistingTimer"), 15,
             "the trial to run")
    d.save_screenshot(str(out / "logged-in.png"))
    s, ev, _ = remote.request("GET", "/api/events?limit=50", cookie="gpt_session=" + d.get_cookie("gpt_session")["value"])
    assert s == 200
    assert any(e["command"] == "Start" and "[from alice-pc]" in e["text"] for e in ev["events"]
               if e["kind"] == "CommandAccepted"), ev
    cookie = d.get_cookie("gpt_session")
    assert cookie["secure"] and cookie["httpOnly"] and cookie["sameSite"] == "Strict", cookie
    d.find_element(By.ID, "btn-stop").click()
    wait_for(lambda: "Stop: accepted" in result.text, 15, "Stop accepted")

    d.find_element(By.ID, "btn-logout").click()
    wait_for(lambda: d.find_element(By.ID, "login").is_displayed(), 15, "the login form after logout")
    assert not d.find_element(By.ID, "main").is_displayed()
    assert d.get_cookie("gpt_session") is None
