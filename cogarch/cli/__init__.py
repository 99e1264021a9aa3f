"""The ``cogarch`` command line (typer). One module per command group."""
