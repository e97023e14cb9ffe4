"""The reproduction of the paper: its figures, its conclusions, and the book's plot style.

Modules
-------
paper
    :func:`paper_figure`: Figs. 2–26 from their captions' parameters (or yours).
conclusions
    The paper's ten conclusions, each checked on the computed figures.
style
    One place for the look of every figure.
prose
    :func:`~fracpipe.figures.prose.glue`: the numbers the chapters glue, rounded to the digits
    the regression compares.
"""
from . import prose, style
from .paper import FIGURES, FigureResult, FigureSpec, paper_figure

__all__ = ["paper_figure", "FIGURES", "FigureResult", "FigureSpec", "style"]
