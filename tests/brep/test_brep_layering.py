"""Layering: OCP is imported only inside parasurf.kernel and parasurf.brep.

Read from the source files' import statements (``ast``), so that a lazy import inside a
function counts as much as one at the top of a module.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

import parasurf

SOURCE = Path(parasurf.__file__).parent

#: the packages that adapt OCP (kernel) or construct with it (brep)
OCP_PACKAGES = ("kernel", "brep")

#: packages that still import OCP while they are rewritten (check/, app/) or whose place is
#: still to be decided (interop/, new: "talks to build123d, CadQuery and OCP by design");
#: the lead empties this list when the restructuring is done
STILL_IMPORTING_OCP_ALLOWLIST = ("check", "app", "interop")

#: what must not import OCP now
OCP_FREE = ("io", "analytic", "part.py", "errors.py", "tolerances.py", "__init__.py")


def ocp_imports(path: Path) -> list[str]:
    """``file:line module`` of every import of OCP (``import OCP...``, ``from OCP... import``) in a file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        found += [f"{path.relative_to(SOURCE)}:{node.lineno} {n}" for n in names if n.split(".")[0] == "OCP"]
    return found


def files_under(entry: str) -> list[Path]:
    target = SOURCE / entry
    return sorted(target.rglob("*.py")) if target.is_dir() else [target]


def test_the_reader_finds_ocp_imports():
    # the kernel is the adapter: if the reader saw nothing there, it would prove nothing elsewhere
    assert ocp_imports(SOURCE / "kernel" / "topo.py")
    assert ocp_imports(SOURCE / "kernel" / "guard.py")


@pytest.mark.parametrize("entry", OCP_FREE)
def test_no_ocp_outside_the_kernel_and_brep(entry):
    assert (SOURCE / entry).exists(), entry
    found = [hit for f in files_under(entry) for hit in ocp_imports(f)]
    assert not found, f"OCP imported outside parasurf.kernel and parasurf.brep: {found}"


def test_every_ocp_import_is_in_an_allowed_package():
    allowed = OCP_PACKAGES + STILL_IMPORTING_OCP_ALLOWLIST
    found = [hit for f in sorted(SOURCE.rglob("*.py"))
             if f.relative_to(SOURCE).parts[0] not in allowed for hit in ocp_imports(f)]
    assert not found, f"OCP imported outside {', '.join(allowed)}: {found}"


def test_importing_brep_does_not_import_scipy():
    # brep.fit imports scipy inside the function that fits; build123d itself imports scipy when
    # a shape is wrapped, so this is checked at import, in a fresh interpreter.
    import subprocess
    import sys
    code = ("import sys, parasurf.brep, parasurf.kernel.evaluate, parasurf.kernel.project; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'scipy'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
