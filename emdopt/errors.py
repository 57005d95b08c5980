"""Exception tree of emdopt.

Every error a user can cause derives from :class:`EmdoptError`; the command line turns it into a
single line on stderr and exit code 2.
"""

from __future__ import annotations


class EmdoptError(Exception):
    """Base class of all emdopt errors."""


class ConfigError(EmdoptError, ValueError):
    """A configuration file or value is malformed (message names file, key and problem)."""


class InfeasibleError(EmdoptError):
    """The tuning problem has no solution inside the platform's workspace."""


class SolverError(EmdoptError, RuntimeError):
    """The numerical solver failed to converge or returned an unusable result."""


class TaskValidityError(ConfigError):
    """A simulated task leaves the validity of the linear model it is flown on (the message names the
    task, the trim, the quantity, its value, the limit and the time)."""


class OutputError(EmdoptError):
    """An output file or folder cannot be written (message names the option and path)."""


INTERRUPTS: list = []
"""Ctrl-C presses the command line has seen during its command (its SIGINT handler appends one
each): a callback that fails while one is noted reports the interrupt, not the failure it caused
inside CasADi's argument conversion."""
