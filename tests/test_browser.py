"""The rendered book as a reader sees it: build the HTML, serve it on localhost and
open pages in headless Chromium (Debian's package, driven by Playwright).

Checks that every image loads, that MathJax typeset the equations (no raw TeX left),
that the paper's equation numbers appear, and saves screenshots under
``_build/screenshots/``.  Needs ``/usr/bin/chromium`` (``.ci/run`` installs it) and a
local MathJax (``npm install --prefix .mathjax mathjax@3.2.2``, also in ``.ci/run``).

The HTML is built from the stored outputs (``execute_notebooks: "off"``, about 30 s instead of
re-executing every chapter): nbval checks that those outputs reproduce, and the README's build
command and ``.ci/run`` build the book with every chapter re-executed under ``-W``.
"""
import functools
import http.server
import os
import pathlib
import shutil
import subprocess
import sys
import threading

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]

pytestmark = pytest.mark.skipif(os.environ.get("FRACPIPE_SKIP_BROWSER") == "1",
                                reason="FRACPIPE_SKIP_BROWSER=1")


def _require(ok, message):
    """Missing browser prerequisites fail in CI (CI=true) and skip, with the fix, elsewhere."""
    if not ok:
        if os.environ.get("CI") == "true":
            pytest.fail(message)
        pytest.skip(message)


def _stored_outputs_config():
    """The book's _config.yml with execution off (local extensions found from anywhere: their
    path is resolved against the configuration file's directory)."""
    text = (ROOT / "_config.yml").read_text()
    for old, new in (("execute_notebooks: force", 'execute_notebooks: "off"'),
                     (": book/_ext", f": {ROOT / 'book' / '_ext'}")):
        assert old in text, f"_config.yml no longer has {old!r}: update tests/test_browser.py"
        text = text.replace(old, new)
    return text


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    _require(os.path.exists(CHROMIUM), "headless Chromium is needed: apt-get install chromium")
    _require((ROOT / ".mathjax/node_modules/mathjax/es5/tex-mml-chtml.js").exists(),
             "a local MathJax is needed for offline math: npm install --prefix .mathjax mathjax@3.2.2")
    out = tmp_path_factory.mktemp("book")
    config = out / "_config.yml"
    config.write_text(_stored_outputs_config())
    jb = shutil.which("jupyter-book") or os.path.join(os.path.dirname(sys.executable), "jupyter-book")
    proc = subprocess.run([jb, "build", str(ROOT), "--config", str(config), "--path-output", str(out),
                           "-W", "--keep-going"], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    html = out / "_build" / "html"
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=str(html))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()


@pytest.fixture(scope="module")
def browser(site):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def _open(browser, url, shot):
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.goto(url, wait_until="load")
    if page.evaluate("() => !!document.querySelector('script[src*=mathjax]')"):
        page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=30000)
        page.evaluate("() => MathJax.startup.promise")
    page.wait_for_function("() => Array.from(document.images).every(i => i.complete)", timeout=30000)
    shots = ROOT / "_build" / "screenshots"
    shots.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(shots / shot), full_page=True)
    return page


def _broken_images(page):
    return page.evaluate("() => Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0))"
                         ".map(i => i.src)")


@pytest.mark.parametrize("path, shot, min_images, min_math", [
    ("book/intro.html", "index.png", 0, 0),
    ("book/primary.html", "primary.png", 7, 10),
    ("book/gallery.html", "gallery.png", 25, 0),
])
def test_page_renders(browser, site, path, shot, min_images, min_math):
    page = _open(browser, f"{site}/{path}", shot)
    assert _broken_images(page) == []
    n_img = page.evaluate("() => document.querySelectorAll('main img').length")
    assert n_img >= min_images
    n_math = page.evaluate("() => document.querySelectorAll('mjx-container').length")
    assert n_math >= min_math
    text = page.evaluate("() => document.querySelector('main').innerText")
    assert "$$" not in text and "\\begin{" not in text
    if path == "book/primary.html":
        # the paper's equation number, in the display and in references to it
        assert "(46)" in text
        captions = page.evaluate("() => Array.from(document.querySelectorAll('span.caption-number'))"
                                 ".map(e => e.innerText.trim())")
        assert captions == [f"Fig. {n}" for n in range(4, 11)]  # the paper's figure numbers
    page.close()


def test_index_redirects_to_intro(browser, site):
    page = browser.new_page()
    page.goto(f"{site}/index.html", wait_until="load")
    page.wait_for_url("**/book/intro.html", timeout=10000)
    assert "fracpipe" in page.title()
    page.close()
