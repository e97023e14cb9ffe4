"""Sphinx extension: number the book's equations as the paper does.

A display equation labelled ``eq-46`` is numbered (46), exactly as the paper's
Eq. (46), both where it is displayed and in every ``{eq}`` reference to it.
Equations that the book adds (labels that are not ``eq-<digits>``) get a chapter
letter and a running number, e.g. (P1), so they cannot be mistaken for the
paper's.  Requires ``math_numfig = False`` (otherwise Sphinx prefixes section
numbers).
"""
import re

from docutils import nodes

PAPER = re.compile(r"eq-(\d+)$")


def _number(app, doctree):
    env = app.env
    domain = env.get_domain("math")
    docname = env.docname
    prefixes = app.config.papereq_prefixes
    prefix = prefixes.get(docname, "B")
    own = 0
    for node in doctree.findall(nodes.math_block):
        label = node.get("label")
        if not label:
            continue
        m = PAPER.match(label)
        if m:
            number = m.group(1)
        else:
            own += 1
            number = f"{prefix}{own}"
        node["number"] = number
        domain.data["objects"][label] = (docname, number)


def setup(app):
    app.add_config_value("papereq_prefixes", {}, "env")
    app.connect("doctree-read", _number)
    return {"version": "1.0", "parallel_read_safe": False, "parallel_write_safe": True}
