"""cogarch.files.paths.shown_path: the paths a tool prints into a pasted command name no
machine's folders."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.files.paths import shown_path


def test_a_path_under_the_current_folder_is_shown_relative(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "knowledge" / "tuned").mkdir(parents=True)
    assert shown_path(tmp_path / "knowledge" / "tuned" / "q-paper-6.yaml") == \
        "knowledge/tuned/q-paper-6.yaml"
    assert shown_path(Path("knowledge/tuned")) == "knowledge/tuned"
    assert shown_path(tmp_path) == "."


@pytest.mark.parametrize("root", ["WORK", "RUNS"])
def test_a_path_elsewhere_is_the_root_and_its_last_two_parts(tmp_path, monkeypatch, root) -> None:
    here, there = tmp_path / "repo", tmp_path / "machine" / "sat" / "tune" / "q-paper-10"
    here.mkdir()
    monkeypatch.chdir(here)
    shown = shown_path(there, root=root)
    assert shown == f"{root}/tune/q-paper-10"
    assert str(tmp_path) not in shown and "machine" not in shown
