"""parasurf: the surfaces of Rogers & Adams' chapter as analytic samples, OpenCascade B-rep and STEP.

This module only re-exports the public names.
"""
from .analytic import *  # noqa: F401,F403
from .analytic import transforms  # noqa: F401
from .analytic.develop import FlatPattern, develop, develop_faces, developability  # noqa: F401
from .errors import *  # noqa: F401,F403
from .part import BookValue, Part  # noqa: F401

try:  # one version, written once: pyproject.toml, read back from the installed metadata
    from importlib.metadata import PackageNotFoundError as _NotInstalled
    from importlib.metadata import version as _version

    __version__ = _version("parasurf")
except _NotInstalled:  # running from a source tree that was never installed
    __version__ = "0+unknown"


def __getattr__(name):
    # The kernel-side layers are imported lazily so that the analytic layer works
    # (and imports fast) without OCP; they fail only when used.
    lazy = {
        "to_brep": ("brep", "to_brep"),
        "cross_check": ("check", "cross_check"),
        "CheckReport": ("check", "CheckReport"),
        "export_step": ("io.export", "export_step"),
        "export_stl": ("io.export", "export_stl"),
        "export_gltf": ("io.export", "export_gltf"),
    }
    if name in lazy:
        import importlib
        mod, attr = lazy[name]
        return getattr(importlib.import_module(f".{mod}", __name__), attr)
    raise AttributeError(f"module 'parasurf' has no attribute {name!r}")
