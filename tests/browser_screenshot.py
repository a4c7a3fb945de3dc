"""Opens a page in Debian's headless Chromium (PyPI playwright, no browser download) and
writes a screenshot of it once `seconds` have passed: python browser_screenshot.py URL PNG
SECONDS. Run as a subprocess, so that it can run inside a test's network namespace."""

import base64
import sys
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

CHROMIUM = "/usr/bin/chromium-headless-shell"
# Flags for a machine without a network: no background fetches, no sandbox as root.
FLAGS = [
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


def main(url: str, png: str, seconds: float) -> None:
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        page.goto(url)
        time.sleep(seconds)
        # Chromium's own capture (DevTools protocol): page.screenshot first awaits
        # document.fonts.ready, which a page busy rendering WebGL in software can hold past its
        # timeout (seen once in three runs here).
        shot = page.context.new_cdp_session(page).send("Page.captureScreenshot", {"format": "png"})
        Path(png).write_bytes(base64.b64decode(shot["data"]))
        browser.close()


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]))
