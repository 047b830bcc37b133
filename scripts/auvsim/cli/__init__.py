"""Command-line entry points of the project (``python scripts/<name>.py`` or
the ``auvsim-<name>`` commands the package installs)."""
