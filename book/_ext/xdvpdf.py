"""Sphinx extension: the PDF's LaTeX passes write no PDF; one conversion at the end makes it.

``jupyter-book build . --builder pdflatex`` runs ``make all-pdf`` in ``_build/latex``, and
Sphinx's Makefile runs ``latexmk -pdf``: with xelatex (``_config.yml``), every pass (three, with
the index between them) then writes the whole PDF, images included.  ``latexmk -xelatex``
makes the same passes with ``xelatex --no-pdf`` and converts the last one with ``xdvipdfmx``,
which is what Sphinx's Makefile recommends ("set LATEXMKOPTS to -xelatex ... for faster
builds").  Measured on the book, in turn: 27.9 s against 19.7 s for the TeX part, the same
212 pages, text and images.  This extension sets that default in the Makefile the build writes;
``LATEXMKOPTS`` in the environment still overrides it (the Makefile assigns with ``?=``).
"""
import pathlib
import re


def _xdv_default(app, exception):
    if exception is not None or app.builder.name != "latex" or app.config.latex_engine != "xelatex":
        return
    make = pathlib.Path(app.builder.outdir) / "Makefile"
    if not make.exists():
        return
    text = make.read_text()
    new, n = re.subn(r"^LATEXMKOPTS \?=[ \t]*$", "LATEXMKOPTS ?= -xelatex", text, flags=re.M)
    if n != 1:
        raise RuntimeError(f"xdvpdf: {make} has no empty 'LATEXMKOPTS ?=' line to set (Sphinx's template changed?)")
    make.write_text(new)


def setup(app):
    app.connect("build-finished", _xdv_default)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
