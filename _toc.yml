format: jb-book
root: book/intro
chapters:
  - file: book/governing
  - file: book/galerkin
  - file: book/linear
  - file: book/primary
  - file: book/superharmonic
  - file: book/subharmonic
  - file: book/errata
  - file: book/bibliography
