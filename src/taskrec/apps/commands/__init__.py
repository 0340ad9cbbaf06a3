"""The ``taskrec`` subcommands, one module per command group.

Each module has ``add_parsers(sub)``, which adds its subcommands' argument parsers, and the
``run_*`` functions they call. A module imports only the standard library at import time (the
command line starts in a fraction of a second); each command imports what it needs when it runs.
"""
