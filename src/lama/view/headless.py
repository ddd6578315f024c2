"""Headless Chromium over the DevTools protocol on a pipe (``--remote-debugging-pipe``):
open a page from ``file://`` with the network off, wait for a flag it sets,
evaluate expressions, take screenshots and collect what its console said.

Used by the view tests and to take the README's picture; needs only the
standard library and a Chromium (Debian's ``chromium``).  The protocol's
messages are JSON, each ended by a NUL byte, Chromium reading on descriptor 3
and writing on descriptor 4.
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import subprocess
import tempfile
import time

from lama.errors import LamaError

#: Where Chromium is looked for, first found wins.
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "chrome")


class BrowserError(LamaError):
    """Chromium could not be started, or the page did not answer as expected."""


def find_chromium() -> str | None:
    """The path of a Chromium on PATH (or $LAMA_CHROMIUM), else None."""
    given = os.environ.get("LAMA_CHROMIUM")
    if given:
        return given
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """One headless Chromium with one page (a context manager)."""

    def __init__(self, width: int = 960, height: int = 640, executable: str | None = None):
        exe = executable or find_chromium()
        if exe is None:
            raise BrowserError(f"expected a Chromium on PATH ({', '.join(CHROMIUM_NAMES)}), found none")
        self._profile = tempfile.mkdtemp(prefix="lama-chromium-")
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()
        args = [exe, "--headless", "--remote-debugging-pipe", "--no-first-run", "--no-default-browser-check",
                f"--user-data-dir={self._profile}", f"--window-size={width},{height}",
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-background-networking",
                "--disable-extensions", "--disable-sync", "--disable-component-update", "--mute-audio",
                "--host-resolver-rules=MAP * ~NOTFOUND", "--allow-file-access-from-files", "about:blank"]
        if os.geteuid() == 0:  # Chromium's sandbox refuses to run as root
            args.insert(1, "--no-sandbox")

        def fds():
            os.dup2(to_child_r, 3)
            os.dup2(from_child_w, 4)

        self._proc = subprocess.Popen(args, pass_fds=(3, 4), preexec_fn=fds, stdin=subprocess.DEVNULL,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        os.close(to_child_r)
        os.close(from_child_w)
        self._buffer = b""
        self._id = 0
        self._events: list[dict] = []
        self.console: list[dict] = []
        self.width, self.height = width, height
        self._session = None
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self._session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Network", "Log"):
            self.call(f"{domain}.enable")
        self.call("Network.emulateNetworkConditions", {"offline": True, "latency": 0, "downloadThroughput": -1,
                                                       "uploadThroughput": -1})
        self.call("Emulation.setDeviceMetricsOverride", {"width": width, "height": height, "deviceScaleFactor": 1,
                                                         "mobile": False})

    # --- the protocol --------------------------------------------------------------
    def _send(self, message: dict) -> None:
        data = json.dumps(message).encode() + b"\0"
        while data:
            n = os.write(self._to_child, data)
            data = data[n:]

    def _receive(self, timeout: float) -> dict:
        deadline = time.monotonic() + timeout
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError(f"expected an answer from Chromium within {timeout} s, found none")
            ready, _, _ = select.select([self._from_child], [], [], left)
            if ready:
                chunk = os.read(self._from_child, 1 << 20)
                if not chunk:
                    err = self._proc.stderr.read().decode(errors="replace")[-2000:] if self._proc.poll() is not None else ""
                    raise BrowserError(f"expected Chromium to keep running, found it gone: {err}")
                self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        message = json.loads(raw)
        if message.get("method") in ("Runtime.consoleAPICalled", "Log.entryAdded", "Runtime.exceptionThrown"):
            self.console.append(_console_entry(message))
        return message

    def call(self, method: str, params: dict | None = None, timeout: float = 30.0) -> dict:
        """Send one command and wait for its answer (events on the way are kept)."""
        self._id += 1
        message = {"id": self._id, "method": method, "params": params or {}}
        if self._session is not None:
            message["sessionId"] = self._session
        self._send(message)
        while True:
            answer = self._receive(timeout)
            if answer.get("id") == self._id:
                if "error" in answer:
                    raise BrowserError(f"expected {method} to succeed, found {answer['error']}")
                return answer.get("result", {})
            self._events.append(answer)

    # --- what tests ask ----------------------------------------------------------------
    def open(self, path: str, ready: str = "window.lama && window.lama.ready === true", timeout: float = 20.0) -> float:
        """Load ``path`` (a file) and wait until ``ready`` is true; the seconds it took."""
        start = time.monotonic()
        self.call("Page.navigate", {"url": "file://" + os.path.abspath(path)})
        while True:
            if self.evaluate(f"!!({ready})"):
                return time.monotonic() - start
            failed = self.evaluate("document.body && document.body.dataset.lamaError || null")
            if failed:
                raise BrowserError(f"expected the page to start, found: {failed}")
            if time.monotonic() - start > timeout:
                raise BrowserError(f"expected the page's ready flag within {timeout} s, found it unset")
            time.sleep(0.05)

    def evaluate(self, expression: str, timeout: float = 30.0):
        """The value of a JavaScript expression in the page (awaited, by value)."""
        result = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                "awaitPromise": True}, timeout)
        if "exceptionDetails" in result:
            raise BrowserError(f"expected {expression!r} to evaluate, found {result['exceptionDetails']}")
        return result["result"].get("value")

    def screenshot(self) -> bytes:
        """The page as a PNG."""
        return base64.b64decode(self.call("Page.captureScreenshot", {"format": "png"})["data"])

    def errors(self) -> list[dict]:
        """What the console said at the level of an error (and uncaught exceptions)."""
        return [c for c in self.console if c["level"] == "error"]

    def close(self) -> None:
        try:
            if self._proc.poll() is None:
                self._session = None
                try:
                    self._send({"id": self._id + 1, "method": "Browser.close", "params": {}})
                except OSError:
                    pass
                try:
                    self._proc.wait(5)
                except subprocess.TimeoutExpired:
                    self._proc.kill()
                    self._proc.wait(5)
        finally:
            for fd in (self._to_child, self._from_child):
                try:
                    os.close(fd)
                except OSError:
                    pass
            if self._proc.stderr:
                self._proc.stderr.close()
            shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> "Browser":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _console_entry(message: dict) -> dict:
    p = message.get("params", {})
    if message["method"] == "Runtime.consoleAPICalled":
        text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
        return {"level": "error" if p.get("type") in ("error", "assert") else p.get("type", "log"), "text": text}
    if message["method"] == "Log.entryAdded":
        e = p.get("entry", {})
        return {"level": e.get("level", "info"), "text": e.get("text", ""), "url": e.get("url")}
    d = p.get("exceptionDetails", {})
    return {"level": "error", "text": d.get("exception", {}).get("description") or d.get("text", "")}


__all__ = ["Browser", "BrowserError", "find_chromium"]
