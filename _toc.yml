# Table of contents (Jupyter Book v1, sphinx-external-toc).
# Reference: https://jupyterbook.org/v1/structure/toc.html
format: jb-book
root: book/intro
chapters:
  - file: book/gridworld
  - file: book/invariant_feature
  - file: book/skills_options
  - file: book/main_results
  - file: book/discussion
  - file: book/bibliography
