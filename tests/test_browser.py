"""The rendered book as a reader gets it: the HTML in a browser, and the PDF.

The HTML is built from the stored outputs (``execute_notebooks: "off"``, about 30 s instead of
re-executing every chapter): nbval checks that those outputs reproduce, and the README's build
command and ``.ci/run`` build the book with every chapter re-executed under ``-W``.  It is
served on localhost and opened in headless Chromium (Debian's package, driven by Playwright):
every image loads, MathJax typeset the equations (no raw TeX left), the paper's equation
numbers appear, and screenshots are saved under ``_build/screenshots/``.  That needs
``/usr/bin/chromium`` (``.ci/run`` installs it) and a local MathJax (``npm install --prefix
.mathjax mathjax@3.2.2``, also in ``.ci/run``).

The PDF is built with the README's builder ("Print the book") into the same folder, after the
HTML, as a reader who builds the book and then prints it does: Sphinx then reads the chapters
once for both (the PDF's build loads the environment the HTML build pickled; measured on the
2-core machine, 35 s for the PDF on it against 52 s from nothing).  It is checked by text
extraction (pdftotext) and image listing (pdfimages), and needs Debian's TeX packages and
poppler-utils (``.ci/run`` installs them).
"""
import functools
import http.server
import os
import pathlib
import re
import shutil
import subprocess
import sys
import threading

import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]

IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def _require(ok, message):
    """Missing prerequisites (the browser's, the PDF's) fail in CI (CI=true) and skip, with the
    fix, elsewhere."""
    if not ok:
        if IN_CI:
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
def stored_build(tmp_path_factory):
    """The folder the HTML book was built in from the stored outputs, under ``-W``, and its
    configuration file; the PDF below is built there too."""
    out = tmp_path_factory.mktemp("book")
    config = out / "_config.yml"
    config.write_text(_stored_outputs_config())
    proc = subprocess.run([_jupyter_book(), "build", str(ROOT), "--config", str(config), "--path-output",
                           str(out), "-W", "--keep-going"], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out, config


def _jupyter_book():
    return shutil.which("jupyter-book") or os.path.join(os.path.dirname(sys.executable), "jupyter-book")


@pytest.fixture(scope="module")
def site(request):
    if os.environ.get("FRACPIPE_SKIP_BROWSER") == "1":
        pytest.skip("FRACPIPE_SKIP_BROWSER=1")
    _require(os.path.exists(CHROMIUM), "headless Chromium is needed: apt-get install chromium")
    _require((ROOT / ".mathjax/node_modules/mathjax/es5/tex-mml-chtml.js").exists(),
             "a local MathJax is needed for offline math: npm install --prefix .mathjax mathjax@3.2.2")
    out, _ = request.getfixturevalue("stored_build")      # (after the checks: a skip is at once)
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


def _tools():
    return all(shutil.which(t) for t in ("xelatex", "latexmk", "pdftotext", "pdfinfo", "pdfimages"))


@pytest.fixture(scope="module")
def pdf(request):
    _require(_tools(), "the PDF needs xelatex, latexmk and poppler-utils, Debian's TeX packages "
                       "(README: Print the book; .ci/run installs them)")
    block = re.search(r"```bash\n(.*?)```", (ROOT / "README.md").read_text().split("## Print the book", 1)[1], re.S)
    cmd = block.group(1).strip().splitlines()[-1]
    assert cmd.endswith("jupyter-book build . --builder pdflatex"), cmd
    # the README's builder, from the stored outputs (no re-execution: the build test does that),
    # in the folder of the HTML build, whose environment it loads
    out, config = request.getfixturevalue("stored_build")
    r = subprocess.run([_jupyter_book(), "build", str(ROOT), "--builder", "pdflatex",
                        "--config", str(config), "--path-output", str(out)],
                       capture_output=True, text=True, cwd=ROOT, timeout=900)
    path = out / "_build" / "latex" / "fracpipe.pdf"
    assert r.returncode == 0 and path.exists(), (r.stdout[-3000:] + r.stderr[-3000:])
    # book/_ext/xdvpdf.py: the passes write .xdv and one xdvipdfmx makes the PDF
    assert "Running 'xdvipdfmx" in r.stdout + r.stderr, r.stdout[-3000:]
    return path


def test_pdf_has_every_chapter_the_figures_equation_numbers_and_bibliography(pdf):
    info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True).stdout
    pages = int(re.search(r"Pages:\s+(\d+)", info).group(1))
    assert pages > 100
    text = subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True, text=True).stdout
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    import json
    for part in toc["parts"]:
        for ch in part["chapters"]:
            f = ROOT / (ch["file"] + (".ipynb" if (ROOT / (ch["file"] + ".ipynb")).exists() else ".md"))
            title = (next(c for c in json.loads(f.read_text())["cells"] if c["cell_type"] == "markdown")["source"][0]
                     if f.suffix == ".ipynb" else f.read_text().splitlines()[0])
            title = title.lstrip("# ").strip().split("(")[0].split(":")[0].strip()
            flat = " ".join(text.replace("\u2019", "'").split()).casefold()
            assert " ".join(title.split()[:3]).casefold() in flat, title
    # the paper's equation numbers (tagged as in the HTML book) and the book's own
    for tag in ("(46)", "(29)", "(P1)", "(S1)", "(H1)"):
        assert tag in text, tag
    assert "Javadi" in text and "Nayfeh" in text                   # the bibliography
    images = subprocess.run(["pdfimages", "-list", str(pdf)], capture_output=True, text=True).stdout
    n_images = len([ln for ln in images.splitlines()[2:] if ln.strip()])
    assert n_images >= 25 + 10                                       # the 25 paper figures and the book's
    for n in (2, 8, 26):
        assert re.search(rf"Fig\.\s*{n}\b", text), n
