"""Sphinx configuration of the cargoride documentation (``make docs``)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE / "_ext"))
sys.path.insert(0, str(ROOT / "src"))
os.environ.setdefault("MPLBACKEND", "Agg")

import file_reference  # noqa: E402
import mutation_equivalents  # noqa: E402
from sphinx_gallery.sorting import FileNameSortKey  # noqa: E402

import cargoride  # noqa: E402

project = "cargoride"
author = "the cargoride developers"
copyright = "the cargoride developers (MIT licence)"
release = version = cargoride.__version__

extensions = [
    "cargoride_docstrings",
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "README.md", "reference/_generated/*.md"]
templates_path = ["_templates"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
suppress_warnings = ["myst.header", "config.cache"]

# The public face of the package: one API page per module.
API_MODULES = [
    "cargoride.simulation",
    "cargoride.batch",
    "cargoride.quarter_car",
    "cargoride.results",
    "cargoride.metrics",
    "cargoride.road",
    "cargoride.scenario",
    "cargoride.errors",
    "cargoride.vehicle.parameters",
    "cargoride.vehicle.layout",
    "cargoride.vehicle.assembly",
    "cargoride.vehicle.quarter_car",
    "cargoride.damper.spencer",
    "cargoride.damper.design",
    "cargoride.damper.sizing",
    "cargoride.damper.rig",
    "cargoride.damper.records",
    "cargoride.damper.record_files",
    "cargoride.damper.io",
    "cargoride.damper.identify.fit",
    "cargoride.damper.identify.options",
    "cargoride.presets.registry",
    "cargoride.presets.paper",
    "cargoride.presets.paper_damper",
    "cargoride.presets.baig",
    "cargoride.presets.corner",
    "cargoride.studies.runner",
    "cargoride.studies.sweep",
    "cargoride.studies.executors",
    "cargoride.studies.paper",
    "cargoride.studies.monte_carlo",
    "cargoride.studies.paper_inverse",
    "cargoride.design.space",
    "cargoride.design.engine",
    "cargoride.design.linear",
    "cargoride.design.truck",
    "cargoride.design.search",
    "cargoride.design.screening",
    "cargoride.design.hardware",
    "cargoride.solver.options",
    "cargoride.solver.case",
    "cargoride.solver.status",
    "cargoride.toml_files",
    "cargoride.csv_files",
    "cargoride.output_folder",
    "cargoride.cargo.kinematics",
    "cargoride.cargo.linear",
    "cargoride.cargo.packaging",
    "cargoride.cargo.spectra",
    "cargoride.cargo.cross_spectra",
    "cargoride.cargo.shock",
    "cargoride.cargo.fatigue",
    "cargoride.cargo.comfort",
    "cargoride.cargo.nonstationary",
    "cargoride.cargo.profiles",
    "cargoride.dashboard.design",
]


def _write_api_index() -> None:
    modules = API_MODULES
    lines = [
        "API reference",
        "=============",
        "",
        "Every public module of cargoride, its functions and classes with their parameters",
        "(units in square brackets), returns and examples.",
        "",
        ".. autosummary::",
        "   :toctree: generated",
        "",
        *[f"   {m}" for m in modules],
        "",
    ]
    text = "\n".join(lines)
    path = HERE / "api.rst"
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")


_write_api_index()
file_reference.write_reference(HERE / "reference" / "_generated")
mutation_equivalents.write_table(
    HERE.parent / "tools" / "mutation_equivalent.toml",
    HERE / "reference" / "_generated" / "mutation_equivalents.md",
)

autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "none"
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_validation_checks: set[str] = set()
numpydoc_xref_param_type = False
numpydoc_class_members_toctree = False
nitpicky = False

sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples" / "gallery"),
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "within_subsection_order": FileNameSortKey,
    "download_all_examples": True,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "image_scrapers": ("matplotlib",),
    "matplotlib_animations": False,
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    "promote_jupyter_magic": False,
}

html_theme = "pydata_sphinx_theme"
html_title = f"cargoride {release}"
html_theme_options = {
    "navigation_depth": 2,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": [],
}
html_static_path = ["_static"]
html_css_files = ["cargoride.css"]
html_show_sourcelink = False
