title: "fracpipe: resonances of a fractional viscoelastic pipe conveying fluid"
author: fracpipe developers
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [_build, book/_ext, .mathjax, .pytest_cache, .hypothesis, .benchmarks, .venv, venv, "**/.venv", "**/venv", tests, benchmarks, .ci, "**.ipynb_checkpoints", "*.egg-info", README.md]

execute:
  execute_notebooks: force
  timeout: 300
  allow_errors: false

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution

bibtex_bibfiles:
  - references.bib

# The repository the book is published from: a placeholder until it is published (README:
# "Publish the book"); the launch buttons stay off until this URL is real.
repository:
  url: https://github.com/OWNER/fracpipe
  path_to_book: ""
  branch: main

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  colab_url: ""
  thebe: false

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true
  extra_footer: |
    <p>fracpipe: code under the <a href="https://opensource.org/license/bsd-3-clause">BSD-3-Clause</a>
    license; the book's text and figures under <a href="https://creativecommons.org/licenses/by/4.0/">CC-BY-4.0</a>.
    The paper's text is not redistributed; only the parameters of its captions, its equation numbers and
    short statements of its conclusions are quoted, and no figure of it is copied.</p>

# The PDF (README: "Print the book"): xelatex for the Unicode in the text; the plain Sphinx
# class, since sphinx-jupyterbook-latex's class needs bbm.sty from a 1.4 GB TeX package
latex:
  latex_engine: xelatex
  use_jupyterbook_latex: false
  latex_documents:
    targetname: fracpipe.tex

sphinx:
  local_extensions:
    samecheckout: book/_ext
    papereq: book/_ext
    localmathjax: book/_ext
    docbars: book/_ext
    parallelread: book/_ext
    precompile: book/_ext
    xdvpdf: book/_ext
  extra_extensions:
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
  config:
    # chapters executed side by side, one per core (book/_ext/parallelread.py); 1: serially
    parallelread_jobs: auto
    # the chapters that take longest, longest first: they start first (measured on a fresh
    # clone, 2026-12-21: beyond 28 s, hb 26, superharmonic 24, subharmonic 20, galerkin 17,
    # primary 15, conclusions 11, verification 11, errata 9, the rest <= 8); the API page
    # (autodoc, 9 s) before them, the longest document of a build from the stored outputs
    # (the tests' HTML: 28.8 and 29.2 s with it first, 37.3 and 38.6 s with it tenth)
    parallelread_first: [book/api, book/beyond, book/hb, book/superharmonic, book/subharmonic,
                         book/galerkin, book/primary, book/conclusions, book/verification,
                         book/errata, book/governing, book/yourpipe, book/linear]
    nb_execution_raise_on_error: true
    nb_kernel_rgx_aliases: {".*": python3}
    nb_merge_streams: true
    numfig: true
    math_numfig: false
    papereq_prefixes:
      book/governing: "G"
      book/galerkin: "R"
      book/linear: "L"
      book/primary: "P"
      book/superharmonic: "S"
      book/subharmonic: "H"
      book/errata: "E"
      book/verification: "V"
      book/hb: "HB"
      book/beyond: "B"
      book/conclusions: "C"
      book/gallery: "Y"
      book/yourpipe: "U"
      book/intro: "I"
    math_eqref_format: "Eq. ({number})"
    numfig_format:
      figure: "Fig. %s"
      table: "Table %s"
    bibtex_reference_style: author_year
    html_theme_options:
      use_download_button: true
      use_fullscreen_button: true
    suppress_warnings: ["mystnb.unknown_mime_type"]
