"""Opens a page in Debian's headless Chromium (PyPI playwright, no browser download) and writes
screenshots of it: python browser_screenshot.py URL DIR FIRST EVERY COUNT writes DIR/shot-K.png
(K = 0 .. COUNT-1) at FIRST + K * EVERY seconds after the page opened, each renamed into place
whole. Run as a subprocess, so that it can run inside a test's network namespace; a test stops
it once a shot shows what it waits for."""

import base64
import os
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


def main(url: str, folder: str, first: float, every: float, count: int) -> None:
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        page.goto(url)
        opened = time.monotonic()
        # Chromium's own capture (DevTools protocol): page.screenshot first awaits
        # document.fonts.ready, which a page busy rendering WebGL in software can hold past its
        # timeout (seen once in three runs here).
        cdp = page.context.new_cdp_session(page)
        for k in range(count):
            time.sleep(max(0.0, opened + first + k * every - time.monotonic()))
            shot = cdp.send("Page.captureScreenshot", {"format": "png"})
            png = Path(folder) / f"shot-{k}.png"
            png.with_suffix(".part").write_bytes(base64.b64decode(shot["data"]))
            os.replace(png.with_suffix(".part"), png)
        browser.close()


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5]))
