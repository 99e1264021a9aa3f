"""Run the CLI in-process the way a user runs it: through main(), so errors map to exit 2."""

from __future__ import annotations

import sys


def cli(argv: list[str], capsys) -> tuple[int, str, str]:
    """Run ``cogarch ARGV``; return (exit status, stdout, stderr)."""
    old = sys.argv
    sys.argv = ["cogarch", *argv]
    try:
        from cogarch.cli.main import main

        main()
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        sys.argv = old
    out, err = capsys.readouterr()
    return code, out, err
