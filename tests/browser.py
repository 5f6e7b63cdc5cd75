"""A real browser for the page's tests: Debian's headless Chromium, driven by Playwright, with
the network cut off (the page must open from disk alone)."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest


def chromium() -> str:
    """The browser's path; a test without one is skipped here and fails in CI (CI=true)."""
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        message = "no Chromium: apt-get install chromium (.ci/run does)"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return found


@dataclass
class Visit:
    """A page opened in the browser, and what it said and asked for."""

    page: Any
    console: list[tuple[str, str]] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)

    @property
    def errors(self) -> list[str]:
        return [text for kind, text in self.console if kind in ("error", "pageerror")]

    def canvas(self) -> bytes:
        """A PNG screenshot of the 3D scene alone."""
        return bytes(self.page.locator("#scene").screenshot())


@contextmanager
def visit(path: Path, width: int = 1400, height: int = 860) -> Iterator[Visit]:
    """``path`` opened from file:// offline, every other request refused (and recorded)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=chromium(),
            args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
        )
        try:
            context = browser.new_context(viewport={"width": width, "height": height}, offline=True)
            page = context.new_page()
            seen = Visit(page)
            page.on("console", lambda m: seen.console.append((m.type, m.text)))
            page.on("pageerror", lambda e: seen.console.append(("pageerror", str(e))))

            def refuse(route: Any) -> None:
                seen.requests.append(route.request.url)
                route.abort()

            page.route(lambda url: not url.startswith("file://"), refuse)
            page.goto(path.resolve().as_uri())
            page.wait_for_function("window.graspView && window.graspView.ready", timeout=120_000)
            yield seen
        finally:
            browser.close()
