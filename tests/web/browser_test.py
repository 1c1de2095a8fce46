#!/usr/bin/python3
"""End-to-end test of rispa-web in a real browser (Debian's chromium, chromium-driver, python3-selenium).

rispad runs on the simulated rig in real time (config/sim.toml), rispa-web in front of it; headless
chromium opens the page and checks: the page loads and the traces advance; a control action without
the token is refused (from the page and by a bare HTTP request) and leaves rispad's state alone;
with the token, disarm and arm change rispad's state; a reload shows the same history; a stopped
rispad shows as disconnected (no state shown). Saves a screenshot. Exit 77: skipped (what is missing).

    tests/web/browser_test.py RISPAD RISPA_WEB SCREENSHOT.png
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

SKIP = 77
SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOKEN = "0123456789abcdef0123456789abcdef"


def skip(reason):
    print(f"SKIPPED: {reason}")
    sys.exit(SKIP)


try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
except ImportError:
    skip("python3-selenium is not installed (scripts/setup installs it)")
CHROMIUM = shutil.which("chromium")
DRIVER = shutil.which("chromedriver")
if not CHROMIUM or not DRIVER:
    skip("chromium or chromium-driver is not installed (scripts/setup installs them)")


def wait_for(what, predicate, timeout_s=20.0):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def rispad_status(path):
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
        s.settimeout(5)
        s.connect(path)
        s.sendall(b'{"cmd":"status"}\n')
        return json.loads(s.makefile().readline())


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def post(url, body, token=None):
    request = urllib.request.Request(url, data=json.dumps(body).encode(), method="POST",
                                     headers={"Content-Type": "application/json",
                                              **({"X-Rispa-Token": token} if token else {})})
    try:
        with urllib.request.urlopen(request, timeout=30) as response:
            return response.status, json.loads(response.read())
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read())


def main():
    rispad_path, web_path, screenshot = sys.argv[1:4]
    scratch = tempfile.mkdtemp(prefix="rispa-web-test-")
    sock = os.path.join(scratch, "rispad.sock")
    token_file = os.path.join(scratch, "web.token")
    with open(token_file, "w") as f:
        f.write(TOKEN + "\n")
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    log = open(os.path.join(scratch, "log.txt"), "w")
    rispad = subprocess.Popen([rispad_path, "--config", os.path.join(SOURCE, "config/sim.toml"), "--socket", sock],
                              stdout=log, stderr=log)
    web = subprocess.Popen([web_path, "--socket", sock, "--listen", f"127.0.0.1:{port}",
                            "--token-file", token_file, "--rate", "10"], stdout=log, stderr=log)
    driver = None
    try:
        wait_for("rispad running", lambda: os.path.exists(sock) and rispad_status(sock)["state"] == "running")
        options = webdriver.ChromeOptions()
        options.binary_location = CHROMIUM
        for argument in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1280,1000"):
            options.add_argument(argument)
        driver = webdriver.Chrome(service=Service(DRIVER), options=options)
        driver.get(url + "/")
        assert driver.title == "RiSPA live view", driver.title
        samples = lambda: driver.execute_script("return window.rispa.samples.length")  # noqa: E731
        last_t = lambda: driver.execute_script(  # noqa: E731
            "const s = window.rispa.samples; return s.length ? s[s.length - 1].t : -1")
        wait_for("samples in the page", lambda: samples() > 20)
        wait_for("rispad connected", lambda: driver.find_element(By.ID, "link").text == "rispad connected")
        t0 = last_t()
        wait_for("the traces advancing", lambda: last_t() > t0 + 1.0)
        assert driver.find_element(By.ID, "state").text == "running"
        print(f"page: {samples()} samples, traces advanced from t = {t0:.1f} s to {last_t():.1f} s")

        # Without the token: refused, from the page and from a bare request (none, wrong), rispad untouched.
        driver.find_element(By.ID, "disarm").click()
        wait_for("the refusal", lambda: "need the token" in driver.find_element(By.ID, "message").text)
        for token in (None, "wrong" + TOKEN[5:]):
            for body in ({"cmd": "disarm"}, {"cmd": "arm"}, {"cmd": "stop"}, {"cmd": "reset"},
                         {"cmd": "program", "type": "preset", "name": "normal"},
                         {"cmd": "protocol", "action": "abort"}):
                code, reply = post(url + "/api/command", body, token)
                assert code == 403 and not reply["ok"], (body, code, reply)
        time.sleep(0.5)
        assert rispad_status(sock)["state"] == "running", "a control action without the token changed rispad"
        print("without the token: refused (page, no header, wrong token), rispad still running")

        # With the token: disarm, then arm, change rispad's state.
        field = driver.find_element(By.ID, "token")
        field.send_keys(TOKEN)
        driver.find_element(By.ID, "disarm").click()
        wait_for("rispad idle", lambda: rispad_status(sock)["state"] == "idle")
        wait_for("the page showing idle", lambda: driver.find_element(By.ID, "state").text == "idle")
        driver.find_element(By.ID, "arm").click()
        wait_for("rispad running again", lambda: rispad_status(sock)["state"] == "running")
        print("with the token: disarm -> idle, arm -> running")
        time.sleep(2)

        # A reload shows the same history (kept by rispa-web, not by the page).
        first_before = driver.execute_script("return window.rispa.samples[0].t")
        count_before = samples()
        driver.refresh()
        wait_for("history after the reload", lambda: samples() >= count_before)
        first_after = driver.execute_script("return window.rispa.samples[0].t")
        assert abs(first_after - first_before) < 1e-6, (first_before, first_after)
        print(f"reload: {samples()} samples from t = {first_after:.1f} s (before: {count_before} from {first_before:.1f} s)")
        time.sleep(3)
        os.makedirs(os.path.dirname(os.path.abspath(screenshot)), exist_ok=True)
        driver.save_screenshot(screenshot)
        print(f"screenshot: {screenshot}")

        # rispad stops: disconnected, the state no longer shown.
        rispad.send_signal(signal.SIGTERM)
        rispad.wait(timeout=10)
        wait_for("the page showing disconnected",
                 lambda: driver.find_element(By.ID, "link").text == "rispad disconnected", timeout_s=10)
        assert driver.find_element(By.ID, "state").text == "— (no link to rispad)"
        print("rispad stopped: the page shows it disconnected, no stale state")
        print("PASSED")
    except BaseException:
        log.flush()
        print(open(os.path.join(scratch, "log.txt")).read()[-4000:])
        raise
    finally:
        if driver:
            driver.quit()
        for process in (web, rispad):
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
                process.wait(timeout=10)
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
