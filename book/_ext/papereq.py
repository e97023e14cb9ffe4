"""Sphinx extension: number the book's equations and figures as the paper does.

A display equation labelled ``eq-46`` is numbered (46), exactly as the paper's
Eq. (46), both where it is displayed and in every ``{eq}`` reference to it.
Equations that the book adds (labels that are not ``eq-<digits>``) get a chapter
letter and a running number, e.g. (P1), so they cannot be mistaken for the
paper's.  Requires ``math_numfig = False`` (otherwise Sphinx prefixes section
numbers).

Figures named ``paper-fig-N`` are numbered N (Fig. 8 in the book is the paper's
Fig. 8); the book's own figures get the chapter letter and a running number.
"""
import re

from docutils import nodes

PAPER = re.compile(r"eq-(\d+)$")
PAPER_FIG = re.compile(r"paper-fig-(\d+)$")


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


def _figures(app, env):
    prefixes = app.config.papereq_prefixes
    for docname, kinds in env.toc_fignumbers.items():
        figs = kinds.get("figure", {})
        own = 0
        for fid in sorted(figs, key=lambda k: figs[k]):
            m = PAPER_FIG.match(fid)
            if m:
                figs[fid] = (int(m.group(1)),)
            else:
                own += 1
                figs[fid] = (f"{prefixes.get(docname, 'B')}{own}",)
    return []


def setup(app):
    app.add_config_value("papereq_prefixes", {}, "env")
    app.connect("doctree-read", _number)
    app.connect("env-get-updated", _figures, priority=900)  # after Sphinx assigns its numbers
    return {"version": "1.0", "parallel_read_safe": False, "parallel_write_safe": True}
