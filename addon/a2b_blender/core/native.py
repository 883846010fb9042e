"""Loads the compiled core `_a2b` that the build stages beside the add-on,
and explains in words why it could not be loaded (missing, or built for
another Python), so that the add-on can register and show the reason."""

import glob
import importlib
import os
import sys

from . import paths

_module = None
_problem = None


def running_python():
    return "%d.%d" % sys.version_info[:2]


def _built_for():
    """Python versions of the _a2b binaries in the add-on folder, e.g. ['3.11']."""
    versions = []
    for path in glob.glob(os.path.join(paths.ADDON_DIR, "_a2b.cpython-*")):
        tag = os.path.basename(path).split(".")[1]  # cpython-311-x86_64-linux-gnu
        digits = tag.split("-")[1]
        versions.append(digits[0] + "." + digits[1:])
    return versions


def load():
    """Returns the _a2b module, or None with problem() saying why."""
    global _module, _problem
    if _module is not None:
        return _module
    try:
        _module = importlib.import_module("." + "_a2b", __package__.rsplit(".", 1)[0])
        _problem = None
    except ImportError as error:
        built = _built_for()
        if not built:
            _problem = "the native module _a2b is missing: build a2b (scripts/dev demo) and install the staged add-on"
        elif running_python() not in built:
            _problem = "the native module was built for Python %s, this Blender runs Python %s: rebuild a2b for Python %s" % (
                ", ".join(built), running_python(), running_python())
        else:
            _problem = "the native module _a2b could not be loaded: %s" % error
    return _module


def problem():
    load()
    return _problem
