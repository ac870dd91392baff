"""The folder a library writer writes into: made when only it is missing, else a plain error.

``export_step("out/cone.step")`` in a fresh folder should just work: the writers create the
target's folder when that folder's own parent exists. Anything further missing is more likely a
typo than an intent, so it is a ``ValueError`` naming the path, never an ``OSError`` naming the
hidden temporary file of :mod:`parasurf.io.atomic`. No OCP here: the report writers use it too.
"""
from __future__ import annotations

from pathlib import Path

__all__ = ["ensure_folder"]


def ensure_folder(target, what: str = "path") -> Path:
    """The folder of ``target``, created when it is missing and its parent exists.

    Parameters
    ----------
    target : str or os.PathLike
        The file about to be written.
    what : str
        The parameter's name, for the message.

    Returns
    -------
    Path
        The folder (``.`` for a bare file name).

    Raises
    ------
    ValueError
        The folder's parent is missing too, or the folder (or its parent) is a file; the message
        names the path.
    """
    target = Path(target)
    folder = target.parent if str(target.parent) else Path(".")
    if folder.is_dir():
        return folder
    if folder.exists():
        raise ValueError(f"{what}: the folder {str(folder)!r} of {str(target)!r} is a file, not a folder")
    parent = folder.parent if str(folder.parent) else Path(".")
    if not parent.is_dir():
        raise ValueError(f"{what}: the folder {str(folder)!r} of {str(target)!r} is missing, and so is its "
                         f"parent {str(parent)!r}: create the folder first")
    try:
        folder.mkdir(exist_ok=True)
    except FileExistsError:
        raise ValueError(f"{what}: the folder {str(folder)!r} of {str(target)!r} is a file, not a folder") from None
    return folder
