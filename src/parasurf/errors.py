"""The project's exception types."""
from __future__ import annotations

__all__ = ["ParasurfError", "KernelError", "CheckFailed", "UserError"]


class ParasurfError(Exception):
    """Base class of parasurf's own errors (bad input is plain ``ValueError``)."""


class KernelError(ParasurfError):
    """OpenCascade failed or returned an invalid result; the message carries the kernel's words."""

    def __init__(self, operation: str, kernel_message: str):
        self.operation = operation
        self.kernel_message = kernel_message
        super().__init__(f"{operation}: {kernel_message}")


class CheckFailed(ParasurfError):
    """A result failed its verification (validity, volume, re-import, cross-check)."""


class UserError(ParasurfError):
    """A mistake on the user's side; its message is one line, fit for the command line."""
