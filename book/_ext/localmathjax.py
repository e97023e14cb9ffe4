"""Sphinx extension: serve MathJax from a local copy when one is installed.

If ``.mathjax/node_modules/mathjax/es5`` exists at the repository root (installed by
``npm install --prefix .mathjax mathjax@3.2.2``, as ``.ci/run`` does), it is copied
into the HTML output and used instead of the CDN, so the book renders its equations
without network access.  Otherwise the default CDN script is kept.
"""
import os


def _configure(app, config):
    root = os.path.abspath(os.path.join(app.confdir))
    es5 = os.path.join(root, ".mathjax", "node_modules", "mathjax", "es5")
    if os.path.isfile(os.path.join(es5, "tex-mml-chtml.js")):
        staging = os.path.join(root, ".mathjax", "static")
        target = os.path.join(staging, "mathjax")
        if not os.path.exists(target):
            os.makedirs(staging, exist_ok=True)
            os.symlink(es5, target)
        config.html_static_path = list(config.html_static_path) + [staging]
        config.mathjax_path = "mathjax/tex-mml-chtml.js"


def setup(app):
    app.connect("config-inited", _configure)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
