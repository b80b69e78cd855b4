"""Named implementations of one kind, chosen by name (qpsolvers' ``solve_function``).

A :class:`Registry` maps names to functions that share one signature (the
batch-FK engines, the IK engines, the reachability oracles' engines, the
executors). ``auto``, where a kind has it, is decided in one place: the
registry's ``auto`` function, which turns the caller's context (a row
count, a robot) into a registered name.

>>> engines = Registry("engine")
>>> engines.register("numpy", lambda job: "numpy")
>>> engines.get("numpy")(None)
'numpy'

An unknown name raises a :class:`~robokin.errors.ChoiceError` (or the
registry's subclass) whose message suggests the nearest name and lists the
valid ones, and whose ``choice`` and ``choices`` carry them.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable
from typing import Generic, TypeVar

from robokin.errors import ChoiceError

F = TypeVar("F", bound=Callable)
AUTO = "auto"


class Registry(Generic[F]):
    """Functions of one kind by name.

    Args:
        kind: What the names choose, for messages (``engine``, ``IK engine``).
        error: The ChoiceError subclass an unknown name raises.
        auto: ``auto(**context) -> name``: makes ``auto`` a valid choice and
            resolves it (None: no ``auto``).

    """

    def __init__(
        self,
        kind: str,
        error: type[ChoiceError] = ChoiceError,
        auto: Callable[..., str] | None = None,
    ):
        self.kind = kind
        self.error = error
        self._auto = auto
        self._functions: dict[str, F] = {}
        self._usable: dict[str, Callable[[], bool]] = {}

    def register(self, name: str, function: F, usable: Callable[[], bool] | None = None) -> F:
        """Add ``function`` under ``name``; ``usable()`` says whether it can run here.

        Returns:
            The function (so the call can decorate a definition).

        Raises:
            ValueError: ``name`` is ``auto`` or already registered (a programming error).

        """
        if name == AUTO or name in self._functions:
            raise ValueError(f"{self.kind} {name!r} cannot be registered twice or as 'auto'")
        self._functions[name] = function
        self._usable[name] = usable or (lambda: True)
        return function

    def registered(self) -> tuple[str, ...]:
        """The registered names, in registration order (``auto`` not included)."""
        return tuple(self._functions)

    def names(self) -> tuple[str, ...]:
        """Every valid choice: ``auto`` (if the registry has it) then the registered names."""
        return ((AUTO,) if self._auto is not None else ()) + self.registered()

    def available(self) -> tuple[str, ...]:
        """The registered names that can run here (their optional dependency is installed)."""
        return tuple(name for name in self._functions if self._usable[name]())

    def check(self, name: str, source: str | None = None, where: str | None = None) -> None:
        """Raise the registry's error if ``name`` is not one of :meth:`names`."""
        if name in self.names():
            return
        valid = self.names()
        near = difflib.get_close_matches(str(name), valid, n=1)
        hint = f"did you mean {near[0]!r}? " if near else ""
        raise self.error(
            f"unknown {self.kind} {name!r}; {hint}valid: {', '.join(valid)}",
            source=source,
            where=where,
            choice=name,
            choices=valid,
        )

    def resolve(
        self, name: str, source: str | None = None, where: str | None = None, **context
    ) -> str:
        """The registered name ``name`` stands for (``auto`` decided from ``context``)."""
        self.check(name, source, where)
        return self._auto(**context) if name == AUTO else name

    def get(self, name: str, source: str | None = None, where: str | None = None, **context) -> F:
        """The function registered under ``name`` (``auto`` resolved from ``context``).

        Raises:
            ChoiceError: Unknown name (the registry's subclass; the message
                lists the valid names and suggests the nearest).

        """
        return self._functions[self.resolve(name, source, where, **context)]


__all__ = ["AUTO", "Registry"]
