"""Tasks on a user's Dask distributed scheduler, every wait bounded.

What can go wrong with a remote scheduler, and what robokin does about it
(``timeout`` is ``--dask-timeout``, :data:`DEFAULT_TIMEOUT` by default):

- An address robokin cannot use (not ``tcp://host:port``; ``tls://`` needs
  certificates robokin does not configure; ``ucx://``, ``inproc://``,
  ``http://`` ...): refused at once by :func:`check_address`, before any
  connection.
- Nothing listens, or the host does not answer: the TCP connection is given
  up after ``timeout``.
- Something accepts the connection but is not a scheduler that speaks (a
  scheduler sends its handshake first; ``distributed.Client`` alone would
  wait for it without end): given up after ``timeout`` (:func:`probe`).
- A scheduler without workers: the job fails once none has joined within
  ``timeout``.
- The workers or the scheduler die while the job runs: the waits poll every
  :data:`POLL` seconds; once the cluster has had no worker, or the client no
  scheduler, for ``timeout``, the job fails with one line. A task whose
  workers keep dying (Dask's ``KilledWorker``) fails it too.

Trust: Dask's protocol unpickles what the scheduler sends, so a scheduler can
run any code in this process. Connect only to a scheduler you run yourself
(docs/security.md).
"""

from __future__ import annotations

import ipaddress
import logging
import re
import socket
import threading
import time
import uuid

from robokin.errors import OptionalDependencyError, ParallelError, RobokinError
from robokin.limits import MAX_DASK_TIMEOUT
from robokin.parallel.executor import Executor
from robokin.parallel.worker import run_task

#: Seconds to wait for a connection, the first worker, or a lost cluster to come back [s].
DEFAULT_TIMEOUT = 10.0
#: How often a wait for results checks the scheduler and its workers [s].
POLL = 0.5
_HOST = re.compile(
    r"^(?=.{1,253}$)[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?(?:\.[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?)*$"
)
_MAX_ADDRESS = 300


def check_address(address: str) -> tuple[str, int]:
    """The (host, port) of a ``tcp://host:port`` (or ``host:port``) scheduler address.

    Raises:
        ParallelError: Any other address (``where="--dask"``), with the reason.
    """
    text = str(address)
    shown = text[:80] + ("..." if len(text) > 80 else "")

    def bad(why: str) -> ParallelError:
        return ParallelError(f"{why}: {shown!r}", where="--dask")

    if len(text) > _MAX_ADDRESS or not text.isprintable():
        raise bad("not a scheduler address")
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    scheme = scheme.lower()
    if scheme == "tls":
        raise bad(
            "tls:// needs client certificates, which robokin does not configure; use "
            "tcp:// to a scheduler of your own (for a remote one, through an SSH tunnel)"
        )
    if scheme != "tcp":
        raise bad(f"unsupported protocol {scheme}://; robokin connects to tcp://HOST:PORT")
    host, colon, port_text = rest.rpartition(":")
    if not colon or not port_text.isdigit() or not host:
        raise bad("expected tcp://HOST:PORT")
    port = int(port_text)
    if not 1 <= port <= 65535:
        raise bad("the port must be in [1, 65535]")
    if host.startswith("[") and host.endswith("]"):
        try:
            ipaddress.IPv6Address(host[1:-1])
        except ValueError as err:
            raise bad("not an IPv6 address") from err
        return host[1:-1], port
    if not _HOST.match(host):
        raise bad("not a host name or IP address")
    return host, port


def probe(host: str, port: int, timeout: float) -> None:
    """Connect and wait for the scheduler's first bytes, at most ``timeout`` seconds in all.

    Raises:
        ParallelError: No connection, or nothing said within the time.
    """
    end = time.monotonic() + timeout
    try:
        with socket.create_connection((host, port), timeout=timeout) as conn:
            conn.settimeout(max(0.05, end - time.monotonic()))
            if not conn.recv(1):
                raise ParallelError(
                    "the scheduler closed the connection",
                    source=f"tcp://{host}:{port}",
                    where="--dask",
                )
    except TimeoutError as err:
        raise ParallelError(
            f"no answer from a Dask scheduler within {timeout:g} s (--dask-timeout)",
            source=f"tcp://{host}:{port}",
            where="--dask",
        ) from err
    except OSError as err:
        raise ParallelError(
            f"cannot connect ({err.strerror or type(err).__name__})",
            source=f"tcp://{host}:{port}",
            where="--dask",
        ) from err


def _import_distributed():
    try:
        import distributed
    except ImportError as err:
        raise OptionalDependencyError(
            "dask[distributed]", "dask", "running jobs on a Dask cluster"
        ) from err
    return distributed


def _silence_distributed() -> None:
    """No log records from distributed (its own handlers print them, whatever the levels)."""
    for name in ["distributed", *logging.root.manager.loggerDict]:
        if name == "distributed" or name.startswith("distributed."):
            logger = logging.getLogger(name)
            logger.setLevel(logging.CRITICAL + 1)
            for handler in logger.handlers:
                handler.setLevel(logging.CRITICAL + 1)


def _with_deadline(call, timeout: float, what: str, source: str):
    """``call()`` in a daemon thread; ParallelError if it has not returned within ``timeout``."""
    box: dict = {}

    def target():
        try:
            box["value"] = call()
        except BaseException as err:  # noqa: BLE001 (handed to the caller)
            box["error"] = err

    thread = threading.Thread(target=target, name="robokin-dask-connect", daemon=True)
    thread.start()
    thread.join(timeout)
    if thread.is_alive():
        raise ParallelError(
            f"{what}: no answer within {timeout:g} s (--dask-timeout)", where="--dask"
        )
    if "error" in box:
        raise box["error"]
    return box["value"]


class DaskExecutor(Executor):
    """Tasks on a running Dask distributed scheduler (see the module docstring).

    Args:
        address: Scheduler address, ``tcp://host:port`` (e.g. ``tcp://10.0.0.5:8786``).
        timeout: Bound of every wait on the cluster [s]: the connection, the
            first worker, a scheduler or workers lost mid-job.
        quiet: Silence distributed's own log records (the command line reports
            a failure in one line of its own).

    Raises:
        ParallelError: A bad address, no scheduler, or no worker within ``timeout``.
    """

    name = "dask"

    def __init__(self, address: str, timeout: float = DEFAULT_TIMEOUT, quiet: bool = False):
        host, port = check_address(address)
        timeout = float(timeout)
        if not 0.0 < timeout <= MAX_DASK_TIMEOUT:
            raise ParallelError(
                f"the timeout must be in (0, {MAX_DASK_TIMEOUT:g}] s, got {timeout:g}",
                where="--dask-timeout",
            )
        distributed = _import_distributed()
        if quiet:
            _silence_distributed()
        self.address = f"tcp://{host}:{port}" if ":" not in host else f"tcp://[{host}]:{port}"
        self.timeout = timeout
        probe(host, port, timeout)

        def connect():
            return distributed.Client(self.address, timeout=f"{timeout}s", set_as_default=False)

        try:
            self._client = _with_deadline(
                connect, timeout + 2.0, "connecting to the scheduler", self.address
            )
        except (OSError, TimeoutError, ValueError) as err:
            raise ParallelError(
                f"cannot connect to the Dask scheduler ({type(err).__name__}: {err})"[:300],
                source=self.address,
                where="--dask",
            ) from err
        try:
            self._client.wait_for_workers(1, timeout=timeout)
        except (TimeoutError, OSError) as err:
            self._client.close(timeout=2)
            raise ParallelError(
                f"the scheduler at {self.address} has no worker (none joined within {timeout:g} s)",
                where="--dask",
            ) from err
        self.workers = self._nthreads() or 1

    def _nthreads(self) -> int:
        info = self._client.scheduler_info()
        return sum(w.get("nthreads", 1) for w in info.get("workers", {}).values())

    def _submit(self, fn, task):
        key = f"{getattr(fn, '__name__', 'task')}-{uuid.uuid4().hex}"  # names the dashboard's bars
        return self._client.submit(run_task, fn, task, key=key, pure=False)

    def _wait_any(self, futures):
        distributed = _import_distributed()
        lost_since = None
        while True:
            try:
                with self._client.as_current():  # wait() asks for the current client
                    distributed.wait(futures, timeout=POLL, return_when="FIRST_COMPLETED")
                return
            except TimeoutError:
                pass
            except Exception as err:  # noqa: BLE001 (futures cancelled: the scheduler is gone)
                raise self._failed(err) from err
            healthy = self._client.status == "running" and self._nthreads() > 0
            now = time.monotonic()
            if healthy:
                lost_since = None
            elif lost_since is None:
                lost_since = now
            elif now - lost_since > self.timeout:
                what = "scheduler" if self._client.status != "running" else "workers"
                raise ParallelError(
                    f"lost the Dask {what} for more than {self.timeout:g} s mid-job",
                    source=self.address,
                    where="--dask",
                )

    def _failed(self, err: BaseException) -> ParallelError:
        what = " ".join(str(err).split())
        return ParallelError(
            f"the job failed on the Dask cluster ({type(err).__name__}: {what})"[:300],
            source=self.address,
            where="--dask",
        )

    def _result(self, future):
        try:
            return future.result()
        except RobokinError:
            raise
        except Exception as err:  # noqa: BLE001 (KilledWorker, CancelledError, CommClosedError...)
            raise self._failed(err) from err

    def imap(self, fn, tasks, window=None, ahead=None):  # noqa: D102
        # 4 tasks per worker in flight: hides the scheduler round trip
        return super().imap(fn, tasks, window or 4 * self.workers, ahead)

    def close(self) -> None:  # noqa: D102
        try:
            self._client.close(timeout=min(self.timeout, 5.0))
        except (OSError, TimeoutError):  # a scheduler already gone: nothing left to release
            pass


__all__ = ["DEFAULT_TIMEOUT", "DaskExecutor", "check_address", "probe"]
