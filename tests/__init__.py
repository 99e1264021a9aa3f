"""The test suite: a regular package, so `tests.` imports find this folder even where another
installed distribution ships a top-level `tests` package (opensimplex, a dependency of the
`crafter` extra, does)."""
