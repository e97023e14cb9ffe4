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


def _latex_tags(app, doctree, docname):
    """For the PDF: LaTeX numbers equations by its own counter, so each numbered equation is
    written with ``\\tag{number}`` (amsmath) and its label inside, and references to it print the
    same number as in the HTML book."""
    if app.builder.format != "latex":
        return
    for node in doctree.findall(nodes.math_block):
        number, label = node.get("number"), node.get("label")
        if not number or not label or node.get("nowrap"):
            continue
        parts = [p.strip() for p in node.astext().split("\n\n") if p.strip()]
        body = ("\\begin{split}%s\\end{split}" % parts[0] if len(parts) == 1 else
                "\\begin{aligned}%s\\end{aligned}" % "\\\\\n".join(parts))
        tex = ("\\begin{equation}\\tag{%s}\\label{equation:%s:%s}\n%s\n\\end{equation}"
               % (number, node.get("docname", docname), label, body))
        node.children = [nodes.Text(tex)]
        node["nowrap"] = True
        node["label"] = None


def setup(app):
    app.add_config_value("papereq_prefixes", {}, "env")
    app.connect("doctree-read", _number)
    app.connect("doctree-resolved", _latex_tags)
    app.connect("env-get-updated", _figures, priority=900)  # after Sphinx assigns its numbers
    # safe for the parallel read: the numbers set in doctree-read travel with each doctree and
    # with the math domain's objects, which Sphinx merges from every process; the figure numbers
    # are set in the main process after the merge (env-get-updated)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
