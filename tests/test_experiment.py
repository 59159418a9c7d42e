"""experiment: worker processes do not outlive a killed parent."""

import os
import signal
import subprocess
import sys
import time

import pytest

PARENT = """
import multiprocessing as mp, sys, time
from roughnav.experiment import _init_worker

def busy(_):  # a trainer in the middle of its run: it is not reading the pool's pipe
    import os
    print(os.getpid(), flush=True)
    end = time.time() + 60
    while time.time() < end:
        pass

if __name__ == "__main__":
    ctx = mp.get_context("spawn")
    pool = ctx.Pool(1, initializer=_init_worker, initargs=(None,))
    pool.map(busy, [0])
"""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as fh:  # a zombie has exited too
        return fh.read().split()[2] != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_training_workers_die_with_a_killed_parent(tmp_path):
    script = tmp_path / "parent.py"
    script.write_text(PARENT)
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    worker = int(parent.stdout.readline())
    assert _alive(worker)
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    deadline = time.time() + 10
    while _alive(worker) and time.time() < deadline:
        time.sleep(0.1)
    assert not _alive(worker)
