"""Part scripts: what a plain Python file exposes to ``parasurf build``.

A part script is an ordinary Python file that builds parasurf objects and lists
them in a module-level ``PARTS`` (a list of :class:`Part`), or defines a function
``parts()`` returning that list. It imports nothing from the kernel side; the
command line builds the B-rep, cross-checks and exports. Numpy only.

A :class:`Part` checks every field when it is made, so that a mistake is reported at the
script's line before any kernel work: a name that is a safe file name on Windows, macOS
and Linux, the flag, the build options, the sample grid (capped), the thickness (at most
the part's size) and the colour.
"""
from __future__ import annotations

import numbers
import os
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .analytic import _validate
from .analytic.base import Surface

__all__ = ["Part", "BookValue", "check_name", "name_key", "NAME_MAX", "MAX_SAMPLES_PER_DIRECTION", "MAX_SAMPLES",
           "MAX_THICKNESS_PER_SIZE", "BUILD_OPTIONS"]

#: longest part name: the files are ``NAME.step`` and ``NAME-deviation.png``, far below every
#: file system's 255, and paths stay short enough for Windows' 260-character default
NAME_MAX = 100
#: ASCII letters, digits, ``-`` and ``_``: the same file name on every file system
#: (no normalisation of accents on macOS, no character Windows forbids)
_NAME_PATTERN = re.compile(r"[A-Za-z0-9_-]+")
#: names Windows reserves for devices, whatever the case and the extension (``con.step`` too)
RESERVED_NAMES = frozenset(["CON", "PRN", "AUX", "NUL", *(f"COM{i}" for i in range(10)),
                            *(f"LPT{i}" for i in range(10))])
#: cross-check grid caps: 512 x 512 samples take seconds and ~200 MB; (2000, 2000) took 34 s and 3 GB
MAX_SAMPLES_PER_DIRECTION = 1024
MAX_SAMPLES = 512 * 512
#: a plate thicker than the part's own size (bounding-box diagonal) is no plate but a mistake of units
MAX_THICKNESS_PER_SIZE = 1.0
#: where a thickness puts the material (``Part.side``), as ``brep.build`` and ``solid_measures`` take it
SIDES = ("outside", "inside", "both")


def check_name(name: Any) -> str:
    """``name`` if it is a part name safe as a file name on Windows, macOS and Linux; else ValueError.

    Examples
    --------
    >>> check_name("fig6_01_cylinder")
    'fig6_01_cylinder'
    >>> check_name("nul")
    Traceback (most recent call last):
    ...
    ValueError: name: 'nul' is a device name Windows reserves (CON, PRN, AUX, NUL, COM0-9, LPT0-9)
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"name: expected a non-empty str, got {name!r}")
    if len(name) > NAME_MAX:
        raise ValueError(f"name: expected at most {NAME_MAX} characters, got {len(name)} ({name[:24]!r}...)")
    if not _NAME_PATTERN.fullmatch(name):
        bad = sorted({c for c in name if not _NAME_PATTERN.fullmatch(c)})
        raise ValueError(f"name: expected a file-safe name (letters A-Z a-z, digits, - and _), got {name!r} "
                         f"(not allowed: {''.join(bad)!r})")
    if name.upper() in RESERVED_NAMES:
        raise ValueError(f"name: {name!r} is a device name Windows reserves (CON, PRN, AUX, NUL, COM0-9, LPT0-9)")
    return name


def name_key(name: str) -> str:
    """What two part names must differ in: case-insensitive file systems (macOS, Windows) fold case."""
    return name.casefold()


def _tolerance_option(value: Any) -> Any:
    return None if value is None else _validate.scalar("build_options['tolerance']", value, positive=True)


#: ``to_brep`` keywords a part may pass in ``build_options``, each with its check (value -> value)
BUILD_OPTIONS = {"tolerance": _tolerance_option}
#: keywords that are fields of the part itself
_FIELD_OPTIONS = ("solid", "thickness", "side")
#: value types other build options may have (stand-in builders of the tests read such options):
#: plain data, so that a part can be copied, sent to a worker and reported
_PLAIN = (str, bool, numbers.Integral, numbers.Real, np.bool_, type(None))


def _plain(value: Any) -> bool:
    if isinstance(value, tuple | list):
        return all(_plain(v) for v in value)
    if isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_ | numbers.Integral):
        return bool(np.isfinite(float(value)))
    return isinstance(value, _PLAIN)


def _build_options(options: Any) -> dict:
    """A copy of ``options`` after checking its keys and values (see ``BUILD_OPTIONS``)."""
    if not isinstance(options, dict):
        raise ValueError(f"build_options: expected a dict, got {type(options).__name__}")
    out = {}
    for key, value in options.items():
        if not isinstance(key, str) or not key.isidentifier():
            raise ValueError(f"build_options: expected keyword names, got the key {key!r}")
        if key in _FIELD_OPTIONS:
            raise ValueError(f"build_options: {key!r} is a field of the part: give it as Part({key}=...)")
        if key in BUILD_OPTIONS:
            out[key] = BUILD_OPTIONS[key](value)
        elif _plain(value):
            out[key] = value
        else:
            raise ValueError(f"build_options[{key!r}]: expected plain data (numbers, str, bool, None or "
                             f"tuples of them), got {type(value).__name__}")
    return out


def _samples(samples: Any) -> tuple[int, int]:
    try:
        n = tuple(samples)
    except TypeError:
        n = ()
    if len(n) != 2:
        raise ValueError(f"samples: expected two integers >= 2, got {samples!r}")
    nu, nv = (_validate.integer("samples", k, minimum=2) for k in n)
    if max(nu, nv) > MAX_SAMPLES_PER_DIRECTION or nu * nv > MAX_SAMPLES:
        raise ValueError(f"samples: at most {MAX_SAMPLES_PER_DIRECTION} per direction and {MAX_SAMPLES} in all "
                         f"(the cross-check's time and memory grow with their product), got {samples!r}")
    return nu, nv


def _thickness(thickness: Any, surface: Surface) -> float | None:
    if thickness is None:
        return None
    t = _validate.scalar("thickness", thickness, positive=True)
    size = float(surface.extent())
    if np.isfinite(size) and size > 0 and t > MAX_THICKNESS_PER_SIZE * size:
        raise ValueError(f"thickness: expected at most {MAX_THICKNESS_PER_SIZE:g} x the part's size "
                         f"(bounding-box diagonal {size:.6g}), got {t:.6g}")
    return t


def _one_line(name: str, value: Any, *, optional: bool = False, empty: bool = True) -> Any:
    if value is None and optional:
        return None
    if not isinstance(value, str):
        raise ValueError(f"{name}: expected a str{' or None' if optional else ''}, got {type(value).__name__}")
    if not empty and not value.strip():
        raise ValueError(f"{name}: expected a non-empty reason, got {value!r}")
    if "\n" in value or "\r" in value:
        raise ValueError(f"{name}: expected one line (it is shown as the part's reason), got {value!r}")
    return value


def _equations(equations: Any) -> tuple[str, ...]:
    if isinstance(equations, str) or not isinstance(equations, tuple | list):
        raise ValueError(f"equations: expected a tuple of str such as ('6-1',), got {equations!r}")
    for e in equations:
        if not isinstance(e, str) or not e.strip():
            raise ValueError(f"equations: expected non-empty str entries, got {e!r}")
    return tuple(equations)


def _solid(solid: Any) -> Any:
    if isinstance(solid, bool | np.bool_):
        return bool(solid)
    if isinstance(solid, str) and solid == "auto":
        return solid
    raise ValueError(f"solid: expected 'auto', True or False, got {solid!r}")


def _color(color: Any) -> tuple[float, float, float]:
    rgb = _validate.finite_array("color", color, ndim=1)
    if rgb.shape != (3,) or rgb.min() < 0 or rgb.max() > 1:
        raise ValueError(f"color: expected three numbers in [0, 1], got {color!r}")
    return float(rgb[0]), float(rgb[1]), float(rgb[2])


def _numbers(name: str, value: Any, size: int | None = None) -> tuple[float, ...]:
    arr = _validate.finite_array(name, value, ndim=1, min_len=1)
    if size is not None and arr.shape[0] != size:
        raise ValueError(f"{name}: expected {size} numbers, got {arr.shape[0]}")
    return tuple(float(x) for x in arr)


#: suffixes of a STEP file given as ``Part.against`` (compared ignoring case)
STEP_SUFFIXES = (".step", ".stp")
#: top-level packages whose objects ``Part.against`` takes as shapes (checked when the part is checked)
SHAPE_LIBRARIES = ("build123d", "cadquery", "OCP")


def _against(against: Any) -> Any:
    """A STEP file path made absolute, or a shape object of a CAD library, or None."""
    if against is None:
        return None
    if isinstance(against, str | os.PathLike):
        path = os.path.abspath(os.fspath(against))
        if not path.lower().endswith(STEP_SUFFIXES):
            raise ValueError(f"against: expected a STEP file ({', '.join(STEP_SUFFIXES)}) or a shape, got {path!r}")
        return path
    if type(against).__module__.partition(".")[0] in SHAPE_LIBRARIES:
        return against
    raise ValueError(f"against: expected a STEP file path or a build123d / CadQuery / OCP shape, "
                     f"got {type(against).__name__}")


def _min_coverage(value: Any, against: Any) -> float | None:
    if value is None:
        return None
    if against is None:
        raise ValueError("min_coverage: only with against= (the share of the samples the user's B-rep carries)")
    share = _validate.scalar("min_coverage", value, positive=True)
    if share > 1:
        raise ValueError(f"min_coverage: expected a fraction in (0, 1], got {share!r}")
    return share


@dataclass(frozen=True)
class BookValue:
    """A value the text prints, beside the one parasurf computes.

    Attributes
    ----------
    label : str
        What it is, e.g. ``"Q(0.5, pi/3)"``.
    params : tuple of float
        The surface parameters (u, v) at which the text evaluates.
    book : tuple of float
        The printed point, as printed (errata included).
    expected : tuple of float
        The mathematically correct point, derived independently of parasurf's code.
    erratum : str
        Empty when the text is right; otherwise what the text got wrong.
    """

    label: str
    params: tuple[float, float]
    book: tuple[float, ...]
    expected: tuple[float, ...]
    erratum: str = ""

    def __post_init__(self) -> None:
        _one_line("label", self.label, empty=False)
        object.__setattr__(self, "params", _numbers("params", self.params, 2))
        object.__setattr__(self, "book", _numbers("book", self.book))
        object.__setattr__(self, "expected", _numbers("expected", self.expected))
        if not isinstance(self.erratum, str):
            raise ValueError(f"erratum: expected a str, got {type(self.erratum).__name__}")

    def computed(self, surface: Surface) -> np.ndarray:
        """The point parasurf computes at ``params``."""
        return surface.evaluate(*self.params)


@dataclass(frozen=True)
class Part:
    """One part of a part script; every field is checked (and sequences made tuples) when it is made.

    Parameters
    ----------
    name : str
        File-safe name (ASCII letters, digits, ``-`` and ``_``; at most ``NAME_MAX`` characters;
        not a device name Windows reserves, such as ``CON`` or ``NUL``); names the STEP file.
        Names must also differ ignoring case over a run (checked when the parts are collected).
    surface : parasurf Surface
        The analytic surface; the B-rep is built from it.
    description : str
        One line for the report.
    equations : tuple of str
        The text's equations it implements, e.g. ``("6-1",)``.
    color : tuple of float
        RGB in [0, 1], written into the STEP file.
    solid : {"auto", True, False}
        Build a solid where the geometry closes ("auto"), insist on one, or keep a face/shell.
    thickness : float, optional
        Thicken an open surface into a solid of this thickness; > 0 and at most
        ``MAX_THICKNESS_PER_SIZE`` times the part's size (``surface.extent()``).
    book : tuple of BookValue
        Values the text prints, reported beside the computed ones.
    flag : str, optional
        Why this part is expected not to pass (e.g. Ex. 6-3 self-intersects), one line; the
        gallery then reports it as flagged with this reason rather than as a failure.
    samples : (int, int)
        Cross-check grid: each >= 2 and <= ``MAX_SAMPLES_PER_DIRECTION``, at most ``MAX_SAMPLES`` in all.
    build_options : dict
        Extra keyword arguments for ``to_brep``: those of ``BUILD_OPTIONS`` are checked there
        (``tolerance``); ``solid``, ``thickness`` and ``side`` are fields of the part; any other must be
        plain data. Copied, so that changing the caller's dict later does not change the part.
    side : {"outside", "inside", "both"}
        With ``thickness``: the material lies along the analytic normal Q_u x Q_v (Eq. 6-13), against
        it, or half on each side.
    against : str, os.PathLike or shape, optional
        The user's own B-rep to check instead of parasurf's build: a STEP file (``.step``,
        ``.stp``; a relative path is taken from the working folder and made absolute; of
        several products, the one named as the part) or a
        build123d, CadQuery or OCP shape (``parasurf check --against`` sets it from the command line).
    min_coverage : float, optional
        With ``against``: the share of the samples the B-rep must carry, in (0, 1]; below 1 the
        deviation is judged on the carried samples (an edited part). Default: all of them.

    Raises
    ------
    ValueError
        Naming the field, what was expected and what was given.
    """

    name: str
    surface: Any
    description: str = ""
    equations: tuple[str, ...] = ()
    color: tuple[float, float, float] = (0.62, 0.66, 0.72)
    solid: Any = "auto"
    thickness: float | None = None
    book: tuple[BookValue, ...] = ()
    flag: str | None = None
    samples: tuple[int, int] = (64, 64)
    build_options: dict = field(default_factory=dict)
    side: str = "outside"
    against: Any = None
    min_coverage: float | None = None

    def __post_init__(self) -> None:
        check_name(self.name)
        if not isinstance(self.surface, Surface):
            raise ValueError(f"surface: expected a parasurf Surface, got {type(self.surface).__name__}")
        _one_line("description", self.description)
        _one_line("flag", self.flag, optional=True, empty=False)
        if isinstance(self.book, BookValue) or not isinstance(self.book, tuple | list):
            raise ValueError(f"book: expected a tuple of BookValue, got {type(self.book).__name__}")
        for b in self.book:
            if not isinstance(b, BookValue):
                raise ValueError(f"book: expected BookValue entries, got {type(b).__name__}")
        checked = {"equations": _equations(self.equations), "color": _color(self.color),
                   "solid": _solid(self.solid), "samples": _samples(self.samples), "book": tuple(self.book),
                   "build_options": _build_options(self.build_options)}
        checked["thickness"] = _thickness(self.thickness, self.surface)
        if not (isinstance(self.side, str) and self.side in SIDES):
            raise ValueError(f"side: expected one of {', '.join(map(repr, SIDES))}, got {self.side!r}")
        checked["against"] = _against(self.against)
        checked["min_coverage"] = _min_coverage(self.min_coverage, checked["against"])
        for key, value in checked.items():
            object.__setattr__(self, key, value)  # frozen: the checked, normalised value is the field
