"""``python -m cogarch`` is the ``cogarch`` command."""

from cogarch.cli.main import main

if __name__ == "__main__":
    main()
