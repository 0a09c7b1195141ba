# Jupyter Book v1 configuration for skillpaper.
# Reference: https://jupyterbook.org/v1/customize/config.html

title: "skillpaper: Selective exploration exploiting skills, reproduced"
author: skillpaper contributors
copyright: "skillpaper contributors"
logo: ""

# Only pages listed in _toc.yml are built; everything else is ignored.
only_build_toc_files: true
exclude_patterns:
  - _build
  - .venv
  - .tools
  - .git
  - .ci
  - .pytest_cache
  - .hypothesis
  - .ruff_cache
  - .skillpaper_cache
  - .numba_cache
  - "**.ipynb_checkpoints"
  - README.md
  - LICENSE
  - benchmarks
  - skillpaper
  - tests
  - tests_browser
  - book/_ext
  - book/data

#######################################################################################
# Execution (mapped by jupyter-book onto MyST-NB's nb_execution_* settings)
execute:
  execute_notebooks: cache   # nb_execution_mode; outputs cached in _build/.jupyter_cache
  timeout: 3600              # nb_execution_timeout, seconds per cell
  allow_errors: false        # nb_execution_allow_errors: a raising cell stops the notebook
  raise_on_error: true       # nb_execution_raise_on_error: an execution error fails the build
  show_tb: true              # nb_execution_show_tb: print the traceback in the build log
  run_in_temp: false         # cwd is the notebook's own folder (book/)
  stderr_output: show

#######################################################################################
# Parsing
parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - dollarmath

#######################################################################################
# Citations (sphinxcontrib-bibtex)
bibtex_bibfiles:
  - references.bib

#######################################################################################
# LaTeX: no PDF is built. sphinx-jupyterbook-latex is off because it turns Sphinx's numfig
# on, which would number the book's own figures 1, 2, ... beside the paper's Fig. 3-11.
latex:
  use_jupyterbook_latex: false

#######################################################################################
# HTML
# No repository is named: the book's own source is offered on the Data page (its git archive,
# packed by book/_ext/source_downloads.py), so no repository, issues or edit button is shown.
# The empty url keeps jupyter-book's default (its own repository) out of the pages.
repository:
  url: ""

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true

# No launch service (Binder, JupyterHub, Colab) is configured, so no launch button is shown;
# notebook_interface is the interface a launch button would open. No live code (thebe) either:
# book/_ext/no_thebe.py keeps sphinx-thebe's default Binder configuration out of every page.
launch_buttons:
  notebook_interface: jupyterlab
  thebe: false

#######################################################################################
# Sphinx
sphinx:
  recursive_update: true   # merge the keys below into jupyter-book's defaults, do not replace them
  extra_extensions:
    - sphinx-mathjax-offline   # MathJax served from _static: formulas render without network
    - sphinx.ext.autodoc
    - sphinx.ext.autosummary
  local_extensions:
    house_docstrings: book/_ext   # renders the package's plain-text docstrings as valid RST
    source_downloads: book/_ext   # packs the source archive and the executed notebooks for the Data page
    no_thebe: book/_ext   # no thebe (Binder) configuration in the pages: the book has no live code
    parallel_safe: book/_ext   # declares two extensions that do not say so parallel-safe: Sphinx runs on every core
  config:
    nb_render_markdown_format: myst   # Markdown outputs may use roles ({ref}, {term})
    numfig: false   # captions name the paper's figure numbers; no book-wide numbering
    autodoc_member_order: bysource
    autosummary_generate: false
    bibtex_reference_style: label   # in-text citations show the entry's label, e.g. [SPS99]
    bibtex_default_style: alpha     # author-initials+year labels, stable whatever the citation order
    html_theme_options:
      use_download_button: true
      # the sidebar holds the current page's branch only: every page no longer carries all 96
      # entries, which made drawing the sidebars a fifth of Sphinx's time
      collapse_navbar: true
    html_static_path: [book/_static]   # the book's own CSS (phone layout: wide content scrolls in its box)
    html_css_files: [skillpaper.css]
    html_js_files: [skillpaper.js]   # wide tables take the full width at desktop size
