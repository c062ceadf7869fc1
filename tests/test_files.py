"""posekit._files.replaced_atomically: a file appears whole or not at all."""

import os
import signal

import pytest

from posekit._files import replaced_atomically


def test_success_renames_and_failure_leaves_the_old_file(tmp_path):
    dest = tmp_path / "out.txt"
    with replaced_atomically(dest) as tmp:
        assert tmp.parent == tmp_path and tmp.name.startswith(".out.txt.") and tmp != dest
        tmp.write_text("new")
        assert not dest.exists()  # nothing visible until the block succeeds
    assert dest.read_text() == "new"
    with pytest.raises(KeyboardInterrupt), replaced_atomically(dest) as tmp:
        tmp.write_text("half")
        raise KeyboardInterrupt
    assert dest.read_text() == "new" and sorted(os.listdir(tmp_path)) == ["out.txt"]


def test_permissions_suffix_and_symlinks(tmp_path):
    (tmp_path / "plain").write_text("")
    dest = tmp_path / "a.gif"
    with replaced_atomically(dest, suffix=".gif") as tmp:
        assert tmp.suffix == ".gif"  # writers that pick the format from the name
        tmp.write_text("x")
    assert dest.stat().st_mode == (tmp_path / "plain").stat().st_mode
    dest.chmod(0o640)
    link = tmp_path / "link.gif"
    link.symlink_to(dest)
    with replaced_atomically(link) as tmp:
        tmp.write_text("y")
    assert link.is_symlink() and dest.read_text() == "y" and dest.stat().st_mode & 0o777 == 0o640


@pytest.mark.skipif(not hasattr(signal, "pthread_sigmask"), reason="POSIX signal masks")
def test_a_signal_while_the_file_is_created_is_handled_inside_the_guard(tmp_path, monkeypatch):
    # regression (a flaky SIGTERM test under load): a signal between mkstemp and the cleanup's
    # try left a stray .part file. It is now recorded over that window and raised again inside the guard.
    import tempfile

    real_mkstemp = tempfile.mkstemp

    def mkstemp_then_signal(*args, **kwargs):
        made = real_mkstemp(*args, **kwargs)
        os.kill(os.getpid(), signal.SIGTERM)  # arrives while the file is not yet guarded
        return made

    def terminate(signum, frame):
        raise KeyboardInterrupt

    before = signal.signal(signal.SIGTERM, terminate)
    monkeypatch.setattr(tempfile, "mkstemp", mkstemp_then_signal)
    try:
        with pytest.raises(KeyboardInterrupt), replaced_atomically(tmp_path / "out.txt"):
            pytest.fail("the block must not start")  # pragma: no cover
    finally:
        signal.signal(signal.SIGTERM, before)
    assert os.listdir(tmp_path) == []
