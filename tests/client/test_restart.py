"""An event stream survives a daemon crash: kill -9, restart on the same port and data
directory, and the iterator resumes from its last seq without duplicates or gaps."""

from __future__ import annotations

import threading
import time

from shearcell.events import Backoff
from scenes import long_scene


def test_stream_resumes_across_a_daemon_restart(make_daemon) -> None:
    daemon = make_daemon()
    scene = long_scene(strain=4.0)
    job = daemon.client().submit(scene)
    errors = []
    seen = []
    restarter = None
    restart_errors: list = []
    stream = job.stream(backoff=Backoff(initial=0.1, maximum=1.0, give_up_after=60),
                        on_reconnect=errors.append, read_timeout=20)
    for event in stream:
        seen.append(event)
        if restarter is None and event.type == "observables" and event.data.get("stage") == "shear":
            # Crash the daemon mid-run; bring it back a moment later, so the iterator
            # meets both a broken connection and refused reconnects.
            port = daemon.port
            daemon.kill()

            def restart() -> None:
                time.sleep(1.0)
                try:
                    daemon.start(port=port)
                except BaseException as exc:  # pytest.fail inside a thread: report it below
                    restart_errors.append(exc)

            restarter = threading.Thread(target=restart)
            restarter.start()
    assert restarter is not None, "the job ended before the shear stage was observed"
    restarter.join()
    assert not restart_errors, f"the daemon did not restart: {restart_errors}"
    assert stream.reconnects >= 1 and errors, "the stream never had to reconnect"
    seqs = [e.seq for e in seen]
    assert seqs == sorted(set(seqs)), "duplicated or out-of-order seq"
    assert seen[-1].type == "end"
    history = list(job.stream())
    assert seqs == [e.seq for e in history], "the resumed stream missed events of the log"
    assert [e.type for e in seen] == [e.type for e in history]
    running = [e for e in history if e.type == "state" and e.data.get("state") == "running"]
    assert len(running) >= 2, "the log does not say that the job resumed after the restart"
    assert job.status()["state"] == "succeeded"


def test_wait_outlives_a_daemon_restart(make_daemon) -> None:
    daemon = make_daemon()
    job = daemon.client().submit(long_scene(strain=4.0))
    outcome: list = []
    waiter = threading.Thread(target=lambda: outcome.append(job.wait(progress=False, poll_interval=0.1,
                                                                     timeout=120)))
    for event in job.stream():
        if event.type == "observables" and event.data.get("stage") == "shear":
            break
    waiter.start()
    port = daemon.port
    daemon.kill()
    time.sleep(1.0)
    daemon.start(port=port)
    waiter.join(timeout=120)
    assert outcome and outcome[0]["state"] == "succeeded"
    running = [e for e in job.stream() if e.type == "state" and e.data.get("state") == "running"]
    assert len(running) >= 2, "the daemon was not killed while the job ran"
