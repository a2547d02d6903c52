"""Exceptions shared by every layer."""


class ShiprollInputError(ValueError):
    """Bad user input: a value, key, file or flag that cannot be used.

    The message is one line naming where the value came from (file, key or flag), what was
    expected and what was received. The CLI prints it and exits with code 2.
    """
