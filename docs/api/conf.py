"""Sphinx configuration of the API reference: ``sphinx-build -b html docs/api docs/api/_build``."""

project = "supercav-env"
author = "The supercav-env authors"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.viewcode"]
napoleon_google_docstring = True
napoleon_numpy_docstring = False
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": True}
autodoc_typehints = "description"
exclude_patterns = ["_build"]
html_theme = "alabaster"
