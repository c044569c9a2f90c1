"""Errors that the command line turns into one line and exit code 2."""


class InputError(ValueError):
    """Bad input from the user: the message names the parameter and how to fix it."""


class ContextError(RuntimeError):
    """No usable OpenGL 4.3 context: the message says what to install or change."""
