"""Errors of the robot half that the CLI reports as one line with their own exit code."""


class DatasetError(Exception):
    """A dataset file that is missing, unreadable or not in this format."""
