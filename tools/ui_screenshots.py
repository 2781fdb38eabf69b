"""Screenshots of the MLflow UI for the docs, taken by headless Chromium of a real store.

Needs Debian's ``chromium`` and the ``websocket-client`` package (not htamp
dependencies: ``python3 -m venv /tmp/shots && /tmp/shots/bin/pip install
websocket-client``). Serve the store first (``mlflow ui --backend-store-uri ... --port
5055``), then::

    /tmp/shots/bin/python tools/ui_screenshots.py --ui http://127.0.0.1:5055 \\
        --experiment 1 --run <invocation run id> --child <motion stage run id> \\
        --files <mission stage run id> --compare <run id> <run id> --out docs/figures

Each page is opened at 1400 x 900, switched to the *Model training* view, given a few
seconds to draw its charts, and saved as a PNG.
"""

from __future__ import annotations

import argparse
import base64
import json
import subprocess
import time
import urllib.request
from pathlib import Path

import websocket

# Click the sidebar's "Model training" toggle and close the assistant panel if shown.
PREPARE = """
(() => {
  const all = [...document.querySelectorAll('button, label, span, div, a')];
  const toggle = all.find(e => e.textContent.trim() === 'Model training' && e.children.length <= 1);
  if (toggle) toggle.click();
  const close = [...document.querySelectorAll('button[aria-label]')]
      .find(b => /close/i.test(b.getAttribute('aria-label')));
  if (close) close.click();
  return !!toggle;
})()
"""


def search_charts(text: str) -> str:
    """JavaScript typing ``text`` into a run's metric-chart search box."""
    return f"""
(() => {{
  const box = document.querySelector('input[placeholder="Search metric charts"]');
  if (!box) return false;
  Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set.call(box, {json.dumps(text)});
  box.dispatchEvent(new Event('input', {{bubbles: true}}));
  return true;
}})()
"""


def click_text(text: str) -> str:
    """JavaScript clicking the innermost element that reads ``text`` (e.g. an artifact)."""
    return f"""
(() => {{
  const hit = [...document.querySelectorAll('*')].reverse()
      .find(e => e.textContent.trim() === {json.dumps(text)});
  if (hit) hit.click();
  return !!hit;
}})()
"""


class Page:
    """One tab of a headless Chromium, driven over the DevTools protocol."""

    def __init__(self, port: int) -> None:
        for _ in range(50):
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/json") as r:
                    tabs = json.load(r)
                break
            except OSError:
                time.sleep(0.2)
        page = next(t for t in tabs if t["type"] == "page")
        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=60)
        self.ids = 0

    def call(self, method: str, **params):
        self.ids += 1
        self.ws.send(json.dumps({"id": self.ids, "method": method, "params": params}))
        while True:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.ids:
                return reply.get("result", {})

    def shot(self, url: str, path: Path, wait_s: float, then: str | None = None) -> None:
        self.call("Page.navigate", url=url)
        time.sleep(wait_s / 2)
        self.call("Runtime.evaluate", expression=PREPARE)
        time.sleep(wait_s / 4)
        if then:
            self.call("Runtime.evaluate", expression=then)
        time.sleep(wait_s / 4)
        data = self.call("Page.captureScreenshot", format="png")["data"]
        path.write_bytes(base64.b64decode(data))
        print(path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ui", default="http://127.0.0.1:5055")
    ap.add_argument("--experiment", required=True)
    ap.add_argument("--run", required=True, help="an invocation run")
    ap.add_argument("--child", required=True, help="a stage run with learning curves")
    ap.add_argument("--files", help="a stage run whose artifacts to show (default: --child)")
    ap.add_argument("--preview", default="mission_timeline.png", help="artifact to open")
    ap.add_argument("--compare", nargs="+", required=True, help="runs to compare")
    ap.add_argument("--out", type=Path, default=Path("docs/figures"))
    ap.add_argument("--wait", type=float, default=8.0, help="seconds per page")
    ap.add_argument("--port", type=int, default=9333)
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    exp, ui = args.experiment, args.ui.rstrip("/")
    runs = json.dumps(args.compare)
    pages = {  # file -> (URL, what to do once it has drawn)
        "mlflow_training_runs.png": (f"{ui}/#/experiments/{exp}/runs", click_text("+")),
        "mlflow_run_overview.png": (f"{ui}/#/experiments/{exp}/runs/{args.run}", None),
        "mlflow_learning_curves.png": (
            f"{ui}/#/experiments/{exp}/runs/{args.child}/model-metrics",
            search_charts("train/episode_return"),
        ),
        "mlflow_artifacts.png": (
            f"{ui}/#/experiments/{exp}/runs/{args.files or args.child}/artifacts",
            click_text(args.preview),
        ),
        "mlflow_compare.png": (
            f"{ui}/#/compare-runs?runs={runs}&experiments={json.dumps([exp])}",
            None,
        ),
    }
    chrome = subprocess.Popen(
        [
            "chromium",
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--window-size=1400,900",
            f"--remote-debugging-port={args.port}",
            "about:blank",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        page = Page(args.port)
        for name, (url, then) in pages.items():
            page.shot(url, args.out / name, args.wait, then)
    finally:
        chrome.terminate()
        chrome.wait(10)


if __name__ == "__main__":
    main()
