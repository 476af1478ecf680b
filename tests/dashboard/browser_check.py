#!/usr/bin/env python3
"""browser_check.py: a real browser (Debian's chromium, headless, driven by chromedriver through
python3-selenium) on phm-dashboard's pages, asserting on what a person sees: the DOM after the scripts ran.

  browser_check.py --url http://127.0.0.1:PORT --actuator ID --rul50 TEXT --others ID,ID --surface S
                   --ready-file F --live-rul50 TEXT --out DIR

1. The fleet page shows a row per actuator; ID's row is first (the most urgent) with the median RUL TEXT
   and its surface S; the services' table shows the dashboard's own heartbeat.
2. It writes --ready-file and waits: the test then publishes a new estimate on phm_rul, and the row must
   show --live-rul50 without a reload (a marker set on the page before survives; the page counted the
   live update).
3. The actuator page of ID draws the RUL fan, the feature with its threshold and the confidence.
Screenshots go to DIR/fleet.png and DIR/actuator.png. Exit 0 ok, 1 failed, 77 no browser here (skip).
"""
import argparse
import shutil
import sys
import tempfile
import time

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.support.ui import WebDriverWait
except ImportError:
    print("python3-selenium is not installed (./phm deps installs it)")
    sys.exit(77)


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", required=True)
    ap.add_argument("--actuator", required=True)
    ap.add_argument("--rul50", required=True)
    ap.add_argument("--others", default="")
    ap.add_argument("--surface", required=True)
    ap.add_argument("--ready-file", required=True)
    ap.add_argument("--live-rul50", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()

    chromium = shutil.which("chromium")
    driver_path = shutil.which("chromedriver")
    if not chromium or not driver_path:
        print("chromium or chromedriver not found (Debian packages chromium chromium-driver; ./phm deps)")
        sys.exit(77)

    profile = tempfile.mkdtemp(prefix="phm-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--no-first-run", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--disable-default-apps", "--no-proxy-server",
                 "--window-size=1400,1000", "--user-data-dir=" + profile):
        opts.add_argument(flag)
    driver = webdriver.Chrome(service=Service(executable_path=driver_path), options=opts)
    try:
        wait = WebDriverWait(driver, 15, poll_frequency=0.05)
        driver.get(a.url + "/")

        # The page rebuilds its table body on every update and every second: read the DOM in one
        # script, never through element references that a re-render makes stale.
        def cell(actuator, field):
            return driver.execute_script(
                "const td = document.querySelector(`#fleet tbody tr[data-actuator=\"${arguments[0]}\"] "
                "td[data-field=\"${arguments[1]}\"]`); return td ? td.textContent : null;", actuator, field)

        try:
            wait.until(lambda d: cell(a.actuator, "rul_p50_h") == a.rul50)
        except Exception:
            table = driver.execute_script("return document.getElementById('fleet').outerHTML;")
            fail(f"the fleet page never showed {a.actuator} with RUL 50 % {a.rul50}: {table[:2000]}")
        rows = driver.execute_script(
            "return [...document.querySelectorAll('#fleet tbody tr')].map((tr) => tr.dataset.actuator);")
        print("fleet rows:", rows)
        expected = [a.actuator] + [x for x in a.others.split(",") if x]
        if sorted(rows) != sorted(expected):
            fail(f"rows {rows}, expected {expected}")
        if rows[0] != a.actuator:
            fail(f"{a.actuator} is not first (most urgent): {rows}")
        surface = cell(a.actuator, "surface_id")
        if surface != a.surface:
            fail(f"{a.actuator}'s surface shows {surface}, expected {a.surface}")
        services = driver.execute_script(
            "return document.querySelectorAll('#services tbody tr[data-service^=\"phm-dashboard/\"]').length;")
        if not services:
            fail("the services' table does not show the dashboard's own heartbeat")
        driver.execute_script("window.__phm_marker = 42;")
        updates_before = int(driver.execute_script("return Number(document.body.dataset.updates || 0);"))

        with open(a.ready_file, "w") as f:
            f.write("ready\n")
        t0 = time.monotonic()
        try:
            WebDriverWait(driver, 10, poll_frequency=0.02).until(
                lambda d: cell(a.actuator, "rul_p50_h") == a.live_rul50)
        except Exception:
            fail(f"the new RUL {a.live_rul50} did not arrive live: the row shows {cell(a.actuator, 'rul_p50_h')}")
        seen_s = time.monotonic() - t0
        if driver.execute_script("return window.__phm_marker;") != 42:
            fail("the page was reloaded")
        updates_after = int(driver.execute_script("return Number(document.body.dataset.updates || 0);"))
        if updates_after <= updates_before:
            fail("no live update counted by the page")
        print(f"live change seen {seen_s * 1000:.0f} ms after ready (includes the test's publication)")
        driver.save_screenshot(a.out + "/fleet.png")

        driver.get(a.url + "/actuators/" + a.actuator)
        counts = ("const c = (id, i) => { const ch = Chart.getChart(id); return ch ? ch.data.datasets[i].data.length : -1; };"
                  "return [c('rul-chart', 0), c('rul-chart', 1), c('rul-chart', 2), c('feature-chart', 0),"
                  " c('feature-chart', 1), c('anomaly-chart', 0)];")
        try:
            wait.until(lambda d: min(d.execute_script(counts)) > 0)
        except Exception:
            fail(f"the actuator page's charts are empty: {driver.execute_script(counts)}")
        n = driver.execute_script(counts)
        print("actuator page points (rul p05, p95, p50, feature, threshold, confidence):", n)
        summary = driver.execute_script(
            "const td = document.querySelector('#summary td[data-field=\"rul_p50_h\"]'); return td ? td.textContent : null;")
        if summary != a.live_rul50:
            fail(f"the actuator page's summary shows RUL 50 % {summary}, expected {a.live_rul50}")
        driver.save_screenshot(a.out + "/actuator.png")
        logs = [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]  # chromedriver keeps them
        if logs:
            fail(f"errors in the browser console: {logs}")
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)
    print("OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
