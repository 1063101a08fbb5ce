"""Errors knotloom raises for input a user can correct."""


class KnotInputError(ValueError):
    """A knot name or code that cannot be read; its message is one line for the user."""
