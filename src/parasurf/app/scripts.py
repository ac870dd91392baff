"""Part scripts: run a plain Python file and collect the parts it lists (see :mod:`parasurf.part`).

Every mistake of the script's author is a :class:`~parasurf.errors.UserError` in one line,
``file:line: Type: message``, naming the line of the script where it happened.
"""
from __future__ import annotations

import contextlib
import runpy
import sys
import traceback
from pathlib import Path

from ..errors import UserError
from ..part import Part

__all__ = ["load_parts", "collect", "one_line"]


def one_line(exc: BaseException) -> str:
    """``Type: message`` of an exception, on one line."""
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _script_location(exc: BaseException, script: Path) -> str:
    """``file:line`` of the deepest traceback frame inside ``script`` (where its author can look)."""
    if isinstance(exc, SyntaxError) and exc.filename and Path(exc.filename).resolve() == script:
        return f"{script}:{exc.lineno}"
    line = None
    for frame in traceback.extract_tb(exc.__traceback__):
        with contextlib.suppress(OSError):
            if Path(frame.filename).resolve() == script:
                line = frame.lineno
    return f"{script}:{line}" if line is not None else str(script)


def _syntax_message(exc: SyntaxError, script: Path) -> str:
    where = ""
    if exc.filename and Path(exc.filename).resolve() != script:
        where = f" (in {exc.filename}:{exc.lineno})"  # a module the script imports
    return f"{type(exc).__name__}: {exc.msg}{where}"


@contextlib.contextmanager
def _script_dir_on_path(folder: Path):
    # Running ``python PART.py`` puts the script's folder first on sys.path; do the same,
    # so a part script can import a helper module next to it.
    sys.path.insert(0, str(folder))
    try:
        yield
    finally:
        with contextlib.suppress(ValueError):
            sys.path.remove(str(folder))


def load_parts(path) -> list[Part]:
    """Run a part script and return the parts it lists.

    Parameters
    ----------
    path : str or os.PathLike
        A Python file with a module-level ``PARTS`` list of :class:`~parasurf.part.Part`,
        or a function ``parts()`` returning such a list.

    Returns
    -------
    list of Part

    Raises
    ------
    UserError
        The file is missing or not a file, the script raises (reported in one line as
        ``file:line: Type: message``), it defines neither ``PARTS`` nor ``parts()``, or
        what it lists is not a list of ``Part`` with distinct names.
    """
    script = Path(path)
    if not script.exists():
        raise UserError(f"{script}: no such file")
    if not script.is_file():
        raise UserError(f"{script}: not a file")
    script = script.resolve()
    try:
        with _script_dir_on_path(script.parent):
            namespace = runpy.run_path(str(script), run_name="__parasurf_part__")
    except KeyboardInterrupt:
        raise
    except SyntaxError as exc:
        raise UserError(f"{_script_location(exc, script)}: {_syntax_message(exc, script)}") from None
    except SystemExit as exc:
        raise UserError(f"{script}: the script called sys.exit({exc.code!r})") from None
    except BaseException as exc:  # noqa: BLE001 - any error of the script is the user's to see
        raise UserError(f"{_script_location(exc, script)}: {one_line(exc)}") from None

    if "PARTS" in namespace:
        found, where = namespace["PARTS"], "PARTS"
    elif callable(namespace.get("parts")):
        try:
            found = namespace["parts"]()
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # noqa: BLE001
            raise UserError(f"{_script_location(exc, script)}: parts() raised {one_line(exc)}") from None
        where = "parts()"
    else:
        raise UserError(f"{script}: defines neither a PARTS list nor a parts() function")

    if isinstance(found, Part):
        found = [found]
    if not isinstance(found, (list, tuple)):
        raise UserError(f"{script}: {where}: expected a list of parasurf.Part, got {type(found).__name__}")
    names = set()
    for i, p in enumerate(found):
        if not isinstance(p, Part):
            raise UserError(f"{script}: {where}[{i}]: expected a parasurf.Part, got {type(p).__name__}")
        if p.name in names:
            raise UserError(f"{script}: {where}[{i}]: part name {p.name!r} is used twice")
        names.add(p.name)
    if not found:
        raise UserError(f"{script}: {where} is empty")
    return list(found)


def collect(paths) -> list[tuple[Path, Part]]:
    """Load every part script in ``paths``; (script, part) pairs with names unique over all."""
    pairs, seen = [], {}
    for path in paths:
        for part in load_parts(path):
            if part.name in seen:
                raise UserError(f"{path}: part name {part.name!r} is also used in {seen[part.name]}")
            seen[part.name] = path
            pairs.append((Path(path), part))
    return pairs

