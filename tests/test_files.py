"""Whole-or-nothing writes: the file appears only on success, with the usual mode."""

from __future__ import annotations

import os

import pytest

from cogarch.files import atomic_path, write_json_atomic


def test_written_file_has_the_usual_mode_and_no_temporaries(tmp_path):
    target = tmp_path / "r.json"
    write_json_atomic(target, {"a": 1})
    assert target.read_text() == '{\n  "a": 1\n}\n'
    mask = os.umask(0o022)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask
    assert list(tmp_path.iterdir()) == [target]


def test_failure_leaves_nothing_and_keeps_the_old_file(tmp_path):
    target = tmp_path / "r.txt"
    target.write_text("old")
    with pytest.raises(ValueError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise ValueError("boom")
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]


def test_a_folder_lock_is_held_once_and_removed_at_the_end(tmp_path):
    """Issue 32: the sweep's lock (a regular file in the folder, gone when the holder ends)."""
    from cogarch.errors import FieldError
    from cogarch.files import folder_lock

    with folder_lock(tmp_path, name="x.lock", field="out", busy="busy here"):
        assert (tmp_path / "x.lock").is_file()
        with pytest.raises(FieldError) as err:
            with folder_lock(tmp_path, name="x.lock", field="out", busy="busy here"):
                pass
        assert str(err.value) == f"out {tmp_path}: busy here"
    assert not (tmp_path / "x.lock").exists()
    with folder_lock(tmp_path, name="x.lock", field="out", busy="busy here"):
        pass  # free again


@pytest.mark.parametrize("kind", ["dangling symlink", "symlink to a file", "fifo", "folder"])
def test_a_folder_lock_is_never_followed_or_waited_on(tmp_path, kind):
    """A lock path that is not a regular file is refused; nothing outside the folder is made."""
    from cogarch.errors import FieldError
    from cogarch.files import folder_lock

    path, outside = tmp_path / "x.lock", tmp_path / "outside" / "target"
    if kind == "dangling symlink":
        path.symlink_to(outside)
    elif kind == "symlink to a file":
        outside.parent.mkdir()
        outside.write_text("keep")
        path.symlink_to(outside)
    elif kind == "fifo":
        os.mkfifo(path)
    else:
        path.mkdir()
    with pytest.raises(FieldError, match="x.lock is (a symlink|a FIFO|a folder)"):
        with folder_lock(tmp_path, name="x.lock", field="out", busy="busy"):
            pass
    assert not outside.exists() or outside.read_text() == "keep"
    assert path.is_symlink() or path.exists()  # left as it was, for the user to look at
