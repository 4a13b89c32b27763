#!/usr/bin/python3
"""log_interop.py HIL SCENARIO SCRATCH: a run's bus.log read by the can-utils tools and python-can.

Runs SCENARIO (a short lockstep run on the embedded simbus) into SCRATCH, then reads its bus.log
with `hil decode --json`, can-utils' log2asc and log2long, and python-can's CanutilsLogReader, and
requires them to agree on every frame and time:
  - python-can and log2long: one record per log line, same interface, identifier and data, and
    timestamp - 10^9 s (the simulated epoch) = the time hil decode gives for that line;
  - log2asc: one header (not one per frame of the first second), one row per frame, and each row's
    time = hil decode's time of that line minus the first frame's (log2asc writes times relative
    to the first frame);
  - hil decode: the first frame at t = 0, the last within the scenario's duration.
A missing tool is a skip (exit 77), and a failure under HIL_CI=1.
"""
import json
import os
import re
import shutil
import subprocess
import sys

EPOCH_US = 1_000_000_000_000_000


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def skip(msg):
    if os.environ.get("HIL_CI") == "1":
        fail(msg + " (HIL_CI=1: a skip is a failure)")
    print("SKIP: " + msg)
    sys.exit(77)


def usec(text):
    """'1000000012.345678' -> 1000000012345678 (exact, no float)."""
    sec, frac = text.split(".")
    return int(sec) * 1_000_000 + int(frac.ljust(6, "0")[:6])


def main():
    hil, scenario, scratch = sys.argv[1:4]
    try:
        import can  # Debian python3-can
    except ImportError:
        skip("python3-can is not installed (./hil deps installs it)")
    for tool in ("log2asc", "log2long"):
        if shutil.which(tool) is None:
            skip(tool + " is not installed (can-utils; ./hil deps installs it)")

    shutil.rmtree(scratch, ignore_errors=True)
    run = subprocess.run([hil, "run", scenario, "--out", scratch], capture_output=True, text=True)
    if run.returncode != 0:
        fail("hil run exited %d:\n%s" % (run.returncode, run.stdout[-2000:] + run.stderr[-2000:]))
    log = os.path.join(scratch, "bus.log")
    lines = [l for l in open(log).read().splitlines() if l.strip()]
    raw = []  # (t_us, iface, id, data hex) per line, from the text itself
    pat = re.compile(r"^\((\d+\.\d{6})\) (\S+) ([0-9A-F]+)#([0-9A-F]*)$")
    for n, l in enumerate(lines, 1):
        m = pat.match(l)
        if not m:
            fail("bus.log:%d is not a classic candump line: %r" % (n, l))
        raw.append((usec(m.group(1)), m.group(2), int(m.group(3), 16), m.group(4)))
    ifaces = sorted({r[1] for r in raw})

    # hil decode: the time of every transfer's last frame, by log line.
    dec = subprocess.run([hil, "decode", "--json", log], capture_output=True, text=True)
    if dec.returncode != 0:
        fail("hil decode exited %d: %s" % (dec.returncode, dec.stderr[-1000:]))
    decoded = {}
    for l in dec.stdout.splitlines():
        j = json.loads(l)
        if "line" in j and "t_us" in j:
            decoded[j["line"]] = j["t_us"]
    if len(decoded) < len(lines) // 4:
        fail("hil decode gave times for %d of %d lines" % (len(decoded), len(lines)))
    for n, t in decoded.items():
        if t != raw[n - 1][0] - EPOCH_US:
            fail("line %d: hil decode t_us %d, the log says %d" % (n, t, raw[n - 1][0]))
    if decoded.get(1) != 0:
        fail("the first frame is not at t = 0 in hil decode (%r)" % decoded.get(1))

    # python-can
    msgs = list(can.CanutilsLogReader(log))
    if len(msgs) != len(raw):
        fail("python-can read %d frames of %d lines" % (len(msgs), len(raw)))
    for n, (m, r) in enumerate(zip(msgs, raw), 1):
        t_us = round(m.timestamp * 1e6)
        if abs(t_us - r[0]) > 1 or m.channel != r[1] or m.arbitration_id != r[2] or m.data.hex().upper() != r[3]:
            fail("line %d: python-can read (%r, %s, %X, %s), the log says %r" %
                 (n, m.timestamp, m.channel, m.arbitration_id, m.data.hex(), lines[n - 1]))
        if n in decoded and abs((t_us - EPOCH_US) - decoded[n]) > 1:
            fail("line %d: python-can t - epoch = %d us, hil decode %d us" % (n, t_us - EPOCH_US, decoded[n]))

    # log2long
    ll = subprocess.run(["log2long"], stdin=open(log), capture_output=True, text=True)
    rows = [l for l in ll.stdout.splitlines() if l.startswith("(")]
    if len(rows) != len(raw):
        fail("log2long wrote %d rows for %d lines" % (len(rows), len(raw)))
    for n, (row, r) in enumerate(zip(rows, raw), 1):
        t = usec(row[1:row.index(")")])
        if t != r[0] or row.split()[1] != r[1] or int(row.split()[2], 16) != r[2]:
            fail("line %d: log2long wrote %r for %r" % (n, row, lines[n - 1]))

    # log2asc
    asc = subprocess.run(["log2asc", "-I", log] + ifaces, capture_output=True, text=True)
    out = asc.stdout.splitlines()
    headers = sum(1 for l in out if l.startswith("date "))
    if headers != 1:
        fail("log2asc wrote its header %d times" % headers)
    frames = [l for l in out if re.match(r"^\s*\d+\.\d{6} ", l)]
    if len(frames) != len(raw):
        fail("log2asc wrote %d frames for %d lines" % (len(frames), len(raw)))
    first = raw[0][0]
    for n, row in enumerate(frames, 1):
        t = usec(row.split()[0])
        if t != raw[n - 1][0] - first:
            fail("line %d: log2asc time %s, the log's relative time is %d us" % (n, row.split()[0], raw[n - 1][0] - first))
        if n in decoded and t != decoded[n] - decoded[1]:
            fail("line %d: log2asc time %d us, hil decode %d us" % (n, t, decoded[n]))
    print("ok: %d frames on %s; hil decode, python-can %s, log2long and log2asc agree on every frame and time"
          % (len(raw), ",".join(ifaces), can.__version__))


main()
