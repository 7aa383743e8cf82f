"""The console's page in Firefox (firefox-esr, headless, over Marionette with
Debian's libfirefox-marionette-perl): a whole trial from the page, as the
Chromium test does with Selenium. Screenshots go to $GPT_TEST_OUTPUT."""
import os
import pathlib
import shutil
import subprocess

import pytest

HERE = pathlib.Path(__file__).resolve().parent


def have_marionette():
    return subprocess.run(["perl", "-MFirefox::Marionette", "-e", "1"], capture_output=True).returncode == 0


def test_trial_from_the_page_in_firefox(console, daemon):
    if shutil.which("firefox-esr") is None and shutil.which("firefox") is None:
        pytest.skip("firefox-esr is not installed (tools/setup installs it)")
    if not have_marionette():
        pytest.skip("libfirefox-marionette-perl is not installed (tools/setup installs it)")
    out = pathlib.Path(os.environ["GPT_TEST_OUTPUT"])
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    r = subprocess.run(["perl", str(HERE / "firefox_trial.pl"), console.url, str(out)],
                       capture_output=True, text=True, timeout=240)
    print(r.stdout)
    assert r.returncode == 0, f"firefox_trial.pl failed:\n{r.stdout}\n{r.stderr[-3000:]}"
    name = [l.split(": ", 1)[1] for l in r.stdout.splitlines() if l.startswith("csv: ")][0]
    csv = daemon["record_dir"] / name
    assert csv.exists() and csv.read_text().splitlines()[0].startswith("t_s,state,")
    assert "subject: 8" in (daemon["record_dir"] / name.replace(".csv", ".yaml")).read_text()
    assert (out / "console-firefox-running.png").stat().st_size > 10000
