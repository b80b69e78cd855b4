"""The accept loop's bounds: the connection cap, eviction of half-open ones, EMFILE."""

import errno
import resource

from robokin.viewer.connections import ConnectionGuard, connection_cap


class Loop:
    def __init__(self):
        self.readers, self.later = set(), []

    def add_reader(self, fd, callback):
        self.readers.add(fd)

    def remove_reader(self, fd):
        self.readers.discard(fd)

    def call_later(self, delay, callback):
        self.later.append((delay, callback))


class NoDescriptors:
    def fileno(self):
        return 99

    def accept(self):
        raise OSError(errno.EMFILE, "Too many open files")


def test_out_of_descriptors_pauses_with_one_line(capsys):
    loop = Loop()
    guard = ConnectionGuard(http=None, sock=NoDescriptors(), loop=loop, max_connections=4)
    guard.start()
    for _ in range(1000):  # the loop would call it on every turn while the socket is readable
        guard._accept()
        for _, resume in [c for c in loop.later if c[1].__name__ == "resume"]:
            resume()
        loop.later = [c for c in loop.later if c[1].__name__ != "resume"]
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot accept a connection" in err
    assert 99 in loop.readers  # accepting again after the pause
    guard.stop()
    assert 99 not in loop.readers


def test_the_cap_is_at_most_half_the_open_file_limit():
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    try:
        resource.setrlimit(resource.RLIMIT_NOFILE, (100, hard))
        assert connection_cap(256) == 50
        assert connection_cap(20) == 20
    finally:
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
