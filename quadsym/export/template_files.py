"""The hand-written C around the generated code, kept as real files: ``templates/*.in``.

The controller API, the SIL runner, the build files and the README of an export (and the
Crazyflie app in ``templates/crazyflie/``) are C, Make and Markdown files a reader can diff and a
compiler can judge; ``string.Template`` ``$``-placeholders mark where an export fills them in
(``$$`` is a literal ``$``). They ship as package data (``pyproject.toml``).
"""

from functools import lru_cache
from importlib import resources
from string import Template

__all__ = ["template", "template_names"]

_FOLDER = "templates"


def _root():
    return resources.files("quadsym.export").joinpath(_FOLDER)


def template_names(folder=""):
    """The output file names of the templates in ``templates/`` (or its sub-folder ``folder``), sorted.

    Parameters
    ----------
    folder : str, optional
        A sub-folder of ``templates/`` (``"crazyflie"``), or ``""`` for the export's own files.

    Returns
    -------
    list of str
        File names without the ``.in`` suffix, e.g. ``["CMakeLists.txt", "Makefile", ...]``.
    """
    base = _root().joinpath(folder) if folder else _root()
    return sorted(item.name[:-3] for item in base.iterdir() if item.is_file() and item.name.endswith(".in"))


@lru_cache(maxsize=None)
def template(name):
    """The ``string.Template`` of output file ``name`` (``"quadsym_controller.c"``, ``"crazyflie/Kbuild"``).

    Parameters
    ----------
    name : str
        The output file's name, with its sub-folder of ``templates/`` if it has one.

    Returns
    -------
    string.Template
        The file's text as a template.
    """
    return Template(_root().joinpath(name + ".in").read_text(encoding="utf-8"))
