"""Long calls release the GIL and stop on Ctrl-C."""

import signal
import subprocess
import sys
import threading
import time

import semgrasp

# A shell that starts its jobs in the background (`cmd &`, no job control) starts them with
# SIGINT ignored, and Python installs no KeyboardInterrupt handler then: the child asks for it.
SCRIPT = r"""
import signal, sys, time, semgrasp
signal.signal(signal.SIGINT, signal.default_int_handler)
mug = semgrasp.Object.load()
print("ready", flush=True)
t = time.monotonic()
try:
    semgrasp.plan(mug, "sah", candidates=200000, threads=1)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted %.3f" % (time.monotonic() - t), flush=True)
"""


def test_ctrl_c_stops_a_plan_with_keyboard_interrupt(tmp_path):
    p = subprocess.Popen([sys.executable, "-c", SCRIPT], stdout=subprocess.PIPE, text=True, cwd=tmp_path)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(1.5)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=120)
    # 200 000 candidates on one thread take minutes; the interrupt ends it right away.
    assert out.startswith("interrupted"), out
    assert p.returncode == 0


def test_other_python_threads_run_while_planning():
    mug = semgrasp.Object.load()
    done = threading.Event()
    ticks = 0

    def work():
        semgrasp.plan(mug, "sah", candidates=300, threads=1)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    # Held, the GIL would let this loop run only between the plan's own Python calls.
    assert ticks > 50
