#!/usr/bin/env python3
"""golden_outputs.py: every scenario's outputs compared with the digests kept in the repository.

    golden_outputs.py GOLDEN RUNS_DIR NAME...                  check (exit 1 naming each difference)
    golden_outputs.py --write GOLDEN RUNS_A,RUNS_B[,...] NAME...  rewrite GOLDEN from two or more runs

RUNS_DIR/NAME is the run folder of scenario NAME (`hil run SCENARIO --out RUNS_DIR/NAME`, as the
harness.scenario.NAME tests leave them). A refactoring must leave every output as it was; a change
that is meant to change outputs rewrites GOLDEN (tests/harness/golden_regenerate.sh runs every
scenario twice and writes it) and the diff of GOLDEN shows which outputs moved.

What is compared, per run folder:
- bus.log, truth.csv and telemetry.csv byte for byte (SHA-256);
- result.json and the processes' reports in it as JSON values, not text: keys in order, numbers as
  the doubles they denote, with what depends on the wall clock, the machine or the checkout's
  location removed (VOLATILE below);
- junit.xml without its time attributes.
An output is kept in GOLDEN only where every run given to --write produced the same digest: a run
whose bus follows the wall clock (real time, a process fault timed by the recorder, frames the
plant does not wait for, stamped on arrival) keeps what is deterministic in it, and always its
verdicts (each check's and expectation's name and pass) when its result.json is not; where
bus.log is not deterministic, what is decoded from it is not kept either (truth.csv and the
verdicts are). A check
compares the outputs GOLDEN lists; a scenario GOLDEN does not know is an error.
"""
import hashlib
import json
import os
import re
import sys

# Keys whose values are timings, resource use, the host's CPUs (and what follows from their number)
# or paths of the checkout.
VOLATILE = {
    # timings and resource use
    "wall_time_s", "real_time_factor", "phases_s", "timing", "cpu_s", "cpu_user_s", "cpu_sys_s",
    "peak_rss_kB", "harness_peak_rss_kB", "rx_sleeps", "rx_spins", "rx_spin_hits", "rx_waits",
    "tx_wakeups", "getset_round_trip_us",
    # the host's CPUs: placement, the busy-wait chosen by their number
    "placement", "cpus", "spin_us", "spin_policy",
    # the scenario file as the command line gave it (the run folder's own paths: see strip)
    "file",
}
OUTPUTS = ("bus.log", "truth.csv", "telemetry.csv")


def strip(value, folder):
    """value without the VOLATILE keys, the run folder's path in strings replaced by <run>."""
    if isinstance(value, dict):
        return {k: strip(v, folder) for k, v in value.items() if k not in VOLATILE}
    if isinstance(value, list):
        return [strip(v, folder) for v in value]
    if isinstance(value, str):
        return value.replace(folder, "<run>")
    return value


def digest(data):
    return hashlib.sha256(data).hexdigest()


def json_digest(value):
    # repr of a float is its shortest round-trip form: equal doubles give equal text.
    return digest(json.dumps(value, sort_keys=False, separators=(",", ":")).encode())


def verdicts(result):
    out = [(c["name"], c["pass"]) for c in result.get("checks", [])]
    out += [(e["name"], e["pass"]) for e in result.get("expectations", [])]
    return out


def entries(runs, name):
    """Every digest of run folder RUNS/NAME: {what: digest}."""
    folder = os.path.join(runs, name)
    path = os.path.join(folder, "result.json")
    if not os.path.isfile(path):
        return {"result.json": "missing"}
    with open(path, encoding="utf-8") as f:
        result = json.load(f)
    rows = {}
    for out in OUTPUTS:
        p = os.path.join(folder, out)
        rows[out] = digest(open(p, "rb").read()) if os.path.isfile(p) else "absent"
    rows["result.json"] = json_digest(strip(result, os.path.abspath(folder)))
    rows["verdicts"] = json_digest(verdicts(result))
    p = os.path.join(folder, "junit.xml")
    if os.path.isfile(p):
        rows["junit.xml"] = digest(re.sub(rb' time="[^"]*"', b"", open(p, "rb").read()))
    return rows


def write(golden, run_dirs, names):
    if len(run_dirs) < 2:
        print("--write needs two or more run folders (RUNS_A,RUNS_B): an output is kept only where they agree",
              file=sys.stderr)
        return 2
    lines = []
    for n in names:
        per_run = [entries(r, n) for r in run_dirs]
        if any(e.get("result.json") == "missing" for e in per_run):
            print(f"{n}: no result.json in every run folder", file=sys.stderr)
            return 1
        agreed = {w: d for w, d in per_run[0].items() if all(e.get(w) == d for e in per_run[1:])}
        if "bus.log" not in agreed:
            # What is decoded from a bus.log that follows the wall clock follows it too, even where
            # these runs happened to agree: only the plant's truth and the verdicts are kept.
            agreed = {w: d for w, d in agreed.items() if w in ("truth.csv", "verdicts")}
        if "result.json" in agreed:
            agreed.pop("verdicts", None)  # implied by result.json
        if not agreed:
            print(f"{n}: not even the verdicts agree between the runs", file=sys.stderr)
            return 1
        lines += [f"{n} {w} {d}" for w, d in agreed.items()]
    tmp = golden + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("# Digests of every scenario's outputs (tests/harness/golden_outputs.py; regenerate with\n")
        f.write("# tests/harness/golden_regenerate.sh; the diff of this file shows which outputs a change moved).\n")
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, golden)
    print(f"wrote {len(lines)} digests of {len(names)} scenarios to {golden}")
    return 0


def check(golden, runs, names):
    want = {}
    with open(golden, encoding="utf-8") as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                n, what, d = line.split()
                want.setdefault(n, {})[what] = d
    bad, compared = [], 0
    for n in names:
        if n not in want:
            bad.append(f"{n}: a scenario {golden} does not know")
            continue
        got = entries(runs, n)
        for what, d in want[n].items():
            compared += 1
            if got.get(what) != d:
                bad.append(f"{n}: {what} differs from the golden digest (run folder {os.path.join(runs, n)})")
    for n in want:
        if n not in names:
            bad.append(f"{n}: in {golden} but no such scenario was run")
    if bad:
        print("\n".join(bad))
        print(f"{len(bad)} differences. If the change is meant to move these outputs, regenerate the digests:\n"
              f"  tests/harness/golden_regenerate.sh BUILD_DIR   (e.g. build/release)\n"
              f"and commit {golden} with the change.")
        return 1
    print(f"ok: {compared} outputs of {len(names)} scenarios as in {golden}")
    return 0


def main(argv):
    mode = check
    if argv[:1] == ["--write"]:
        mode, argv = write, argv[1:]
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    golden, runs, names = argv[0], argv[1], sorted(argv[2:])
    if mode is write:
        return write(golden, runs.split(","), names)
    return check(golden, runs, names)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
