"""Exceptions raised by railss.

Every error that a user can cause by giving a bad value is an
:class:`InputError`, and so a :class:`ValueError`: ``except ValueError``
catches them all.  The message names the parameter, the value and the rule
that was broken; the command line prints it as one line on stderr and exits
with status 2.
"""

from __future__ import annotations

import os

__all__ = ["InputError", "ParameterError", "ParameterFileError", "RailssError"]


class RailssError(ValueError):
    """Base class of every input error raised by railss.

    Picklable whatever the subclass's signature (its message and attributes
    are restored as they are), so that an error raised in a worker process
    reaches the caller whole.
    """

    def __reduce__(self):
        return _restore, (type(self), self.args, dict(self.__dict__))


def _restore(cls: type, args: tuple, state: dict) -> RailssError:
    """An error of ``cls`` with its message ``args`` and attributes ``state``, unpickled."""
    exc = cls.__new__(cls, *args)
    exc.args = args
    exc.__dict__.update(state)
    return exc


class InputError(RailssError):
    """A bad input: an unknown name, a value out of range, a file that cannot be read.

    Parameters
    ----------
    name : str
        The parameter, argument or command-line option at fault.
    value : object
        The value it was given.
    rule : str
        The rule the value breaks (``"must be > 0"``, ...).

    Attributes
    ----------
    name, value, rule
        As given; the message is ``f"{name} = {value!r}: {rule}"``.
    """

    def __init__(self, name: str, value: object, rule: str) -> None:
        self.name = name
        self.value = value
        self.rule = rule
        super().__init__(f"{name} = {value!r}: {rule}")


class ParameterError(InputError):
    """A vehicle parameter (or a damping-ratio knob) is not physical.

    Parameters
    ----------
    name : str
        The parameter's public name (``m_c``, ``zeta_c``, ...).
    value : object
        The value it was given.
    rule : str
        The rule the value breaks.
    """


class ParameterFileError(InputError):
    """A parameter file holds an invalid entry, or is not valid TOML.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    name : str or None
        The key at fault, or ``None`` for the file as a whole (a syntax error).
    value : object
        The key's value (ignored when ``name`` is ``None``).
    rule : str
        The rule the entry breaks.
    option : str, optional
        The command-line option that named the file (``--params``); it leads
        the message when given.

    Attributes
    ----------
    path : str
        The file.
    key : str or None
        The key at fault.
    option : str or None
        As given.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        name: str | None,
        value: object,
        rule: str,
        *,
        option: str | None = None,
    ) -> None:
        super().__init__(name or option or "path", value, rule)
        self.path = os.fsdecode(path)
        self.key = name
        self.option = option
        where = f"{option} {self.path}" if option else self.path
        entry = f"{name} = {value!r}: {rule}" if name else rule
        self.args = (f"{where}: {entry}",)
