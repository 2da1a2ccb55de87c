"""The one exception type the command line turns into a one-line message and exit status 2."""


class UserError(Exception):
    """A mistake in what the user asked for (bad value, unreadable file, foreign store)."""
