"""File helpers, one job a module: :mod:`~cogarch.files.atomic` (whole-or-nothing writes),
:mod:`~cogarch.files.regular` (capped reads of regular files only),
:mod:`~cogarch.files.strictjson` (strict JSON in and out) and :mod:`~cogarch.files.paths`
(output path checks before a run)."""
