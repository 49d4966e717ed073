"""The explorer in a real browser: JupyterLab on localhost, Debian's chromium via playwright.

The test serves a copy of ``notebooks/`` (outputs and saved widget state stripped,
so that everything on the page comes from the live kernel), opens
``09_explorer.ipynb``, runs all cells from the Run menu, drags the b slider of the
Fig. 8 explorer and reads the new η* from the page, then checks it against
:class:`fti_analysis.design.ForceLoop` for the b the slider's readout shows.  It
saves a screenshot (``FTI_SCREENSHOT_DIR`` chooses where; README's
``figures/explorer.png`` is made that way).

Needs ``chromium`` (Debian: ``apt-get update && apt-get install -y chromium``);
without it the test is skipped with that reason.  ``.ci/run`` installs it and
refuses a run in which this test did not pass.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

pytestmark = pytest.mark.skipif(
    CHROMIUM is None,
    reason="needs a chromium browser: run `apt-get update && apt-get install -y chromium`, "
    "then `pytest tests/test_browser.py` (.ci/run does both)",
)

#: Seconds allowed for JupyterLab to start, the page to load, and the notebook to run.
SERVER_START, PAGE_LOAD, RUN_ALL = 60, 90, 180


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    root = tmp_path_factory.mktemp("lab")
    nb = nbformat.read(ROOT / "notebooks" / "09_explorer.ipynb", as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    nb.metadata.pop("widgets", None)
    nbformat.write(nb, root / "09_explorer.ipynb")
    port, token = _free_port(), "fti-browser-test"
    # a fresh user settings folder: no news toast over the page
    settings = root / ".lab-settings" / "@jupyterlab" / "apputils-extension"
    settings.mkdir(parents=True)
    (settings / "notification.jupyterlab-settings").write_text('{"fetchNews": "false"}')
    env = dict(
        os.environ,
        JUPYTER_CONFIG_DIR=str(root / ".jupyter-config"),
        JUPYTERLAB_SETTINGS_DIR=str(root / ".lab-settings"),
        JUPYTERLAB_WORKSPACES_DIR=str(root / ".lab-workspaces"),
    )
    cmd = [
        sys.executable, "-m", "jupyter", "lab", "--no-browser", "--allow-root",
        f"--ServerApp.port={port}", "--ServerApp.ip=127.0.0.1",
        f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root}",
        "--LabApp.news_url=", "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
    ]  # fmt: skip
    log = open(root / "server.log", "w")  # noqa: SIM115 (closed below)
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=root)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + SERVER_START
    while True:
        try:
            urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=2)
            break
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                log.close()
                pytest.fail(f"JupyterLab did not start:\n{(root / 'server.log').read_text()}")
            time.sleep(0.5)
    yield url, token, root
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
    log.close()


def _accept_dialogs(page) -> None:
    """Accept a dialog JupyterLab may put up (now and then: "Select Kernel", with the
    notebook's own python3 preselected)."""
    page.wait_for_timeout(500)
    dialog = page.locator(".jp-Dialog .jp-mod-accept")
    if dialog.count():
        dialog.first.click()


def _run_all(page) -> None:
    _accept_dialogs(page)
    page.click("li.lm-MenuBar-item:has-text('Run')")
    page.click("li.lm-Menu-item[data-command='runmenu:run-all']")


def test_the_explorer_runs_in_jupyterlab_and_the_b_slider_moves_eta_star(lab, tmp_path):
    from playwright.sync_api import sync_playwright

    from fti_analysis.design import ForceLoop

    url, token, root = lab
    shots = Path(os.environ.get("FTI_SCREENSHOT_DIR", tmp_path))
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1700, "height": 1900})
        page.goto(f"{url}/lab/tree/09_explorer.ipynb?token={token}")
        page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=PAGE_LOAD * 1000)
        # the kernel must be up before "Run All Cells"
        page.wait_for_selector(
            ".jp-Notebook-ExecutionIndicator[data-status='idle']", timeout=PAGE_LOAD * 1000
        )
        _run_all(page)
        started, retried = time.monotonic(), False
        # the last cell draws the Sec. VIII robot run: wait for both explorers' results
        status = page.locator(".fti-robot-status")
        errors = page.locator(
            ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr']",
            has_text="Error",
        )
        deadline = time.monotonic() + RUN_ALL
        while not (status.count() == 2 and "done" in (status.nth(1).text_content() or "")):
            _accept_dialogs(page)
            if not retried and time.monotonic() - started > 45 and not status.count():
                _run_all(page)  # a dialog took the first click: nothing has run
                retried = True
            if errors.count():
                pytest.fail(
                    f"a notebook cell failed in the browser:\n{errors.first.text_content()}"
                )
            if time.monotonic() > deadline:
                page.screenshot(path=str(shots / "explorer-timeout.png"))
                texts = [status.nth(i).text_content() for i in range(status.count())]
                pytest.fail(f"the notebook did not finish in {RUN_ALL} s; robot status: {texts}")
            time.sleep(0.5)
        assert "done" in status.nth(0).text_content()
        eta_star = page.locator(".fti-eta-star").first
        before = float(eta_star.text_content())
        assert abs(before - 0.7879) < 5e-4  # the Fig. 8 preset, from the live kernel
        slider = page.locator(".widget-hslider", has=page.locator("text=b (N s/m)")).first
        handle = slider.locator(".noUi-handle")
        readout = slider.locator(".widget-readout")
        b_before = readout.text_content()
        # the last redraws after the robot runs can still move the layout under the mouse
        # (seen with the slower Nehalem BLAS kernel): let it settle, and drag again where a
        # drag missed the handle (the readout did not move)
        for _ in range(3):
            slider.scroll_into_view_if_needed()
            page.wait_for_timeout(1000)
            box = handle.bounding_box()
            x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
            page.mouse.move(x, y)
            page.mouse.down()
            page.mouse.move(x + 12, y, steps=4)
            page.mouse.up()
            page.wait_for_timeout(1000)
            if readout.text_content() != b_before:
                break
        deadline = time.monotonic() + 30
        while float(eta_star.text_content()) == before:
            assert time.monotonic() < deadline, "eta* did not change after the b slider moved"
            time.sleep(0.2)
        after = float(eta_star.text_content())
        b_shown = float(slider.locator(".widget-readout").text_content())
        page.locator(".fti-verdict").first.scroll_into_view_if_needed()
        shots.mkdir(parents=True, exist_ok=True)
        widget = page.locator(".widget-vbox", has=page.locator(".fti-verdict")).first
        widget.screenshot(path=str(shots / "explorer.png"))
        browser.close()
    # the page's eta* is ForceLoop's for the slider's b (shown to 4 digits: eta* moves
    # by about 3e-4 per N s/m here, so the readout's rounding is worth < 2e-4)
    assert b_shown > 440.0 and after != before
    expected = ForceLoop(1.0, b_shown, 0.005, T=0.001).eta_bound_over(4e4, 8e4)[0]
    assert abs(after - expected) < 5e-4
    png = (shots / "explorer.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
