"""Fixtures for the real-browser tests: one headless Debian Chromium per session and the dashboard
in-process on 127.0.0.1 (a free port). Helpers are in ``browser_helpers.py``.

Playwright drives ``/usr/bin/chromium`` (``sh tests/run.sh`` installs it); its own browser download is
never used. Without Chromium or Playwright the browser tests are skipped.
"""

from __future__ import annotations

from pathlib import Path

import pytest

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="session")
def browser():
    sync_api = pytest.importorskip("playwright.sync_api")
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} not found (sh tests/run.sh installs Debian's chromium)")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture(scope="session")
def dashboard():
    """The app on 127.0.0.1, a free port, software-WebGL friendly (no environment map), no log at start,
    on the seed's coefficient set (the tests check its behaviour; the app's own default is DEFAULT_PRESET)."""
    from dashboard.app import DashboardApp
    from model.flight.presets import get_preset

    app = DashboardApp(host="127.0.0.1", port=0, environment_map=False, logs=[], params=get_preset("seed-2018"),
                       params_name="seed-2018")
    yield app
    app.stop()


@pytest.fixture(scope="session")
def shots(tmp_path_factory) -> Path:
    """Where the tests save screenshots (the test session's tmp dir)."""
    return tmp_path_factory.mktemp("screenshots")


@pytest.fixture(scope="module")
def tab(browser, dashboard):
    """One tab per test module on the shared server, its start-up notifications dismissed (a module may
    define its own)."""
    from browser_helpers import close_tab, dismiss_all, open_tab

    t = open_tab(browser, dashboard, accept_downloads=True)
    dismiss_all(t.page)
    yield t
    close_tab(t)
