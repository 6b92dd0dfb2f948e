"""The one kind of error a user can cause: bad input, named and explained.

Every error the CLI reports with a clear message and exit status 2 derives from `UserError`
(a malformed geometry, path program or drive train, an unreadable file, a bad argument). Any
other exception is a bug and is shown as one, with its traceback.
"""
from __future__ import annotations


class UserError(ValueError):
    """Input that cannot be used; the message names the file, field or argument and why."""


class UsageError(UserError):
    """A command line the command cannot run: wrong number of values, conflicting options."""
