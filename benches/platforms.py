"""Per-step cost of the FMI 3.0 binaries that run here under emulation, as ratios to the
native x86_64 Linux binary measured in the same run (information only, not a goal):

    .venv/bin/python benches/platforms.py [--steps 200000] [--repeats 3]

after `bash .ci/build-all`. Each binary runs the C master of the platform tests
(tests/c/platform_master.c: x86_64 Linux natively, aarch64 Linux under qemu-aarch64,
Windows under wine64) over a ball bouncing on a slope with gravity at h = 1e-4 s; the
cost of a step is the time of N steps less that of none (start-up of the emulator and of
the instance), over N, the best of the repeats.
"""

import argparse
import pathlib
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "fmpy_tests"))

from test_platforms import Vars, binaries, host_path, launcher, library, master  # noqa: E402


def script(v, steps):
    values = {"g": 9.81, "theta": 0.3, "phi": 0.6, "R_en": 0.5, "m": 10.0, "k_t": 1e5, "x3": 1.0, "v1": 0.3}
    lines = ["new bench"] + [f"real {v.vr[n]} {x}" for n, x in values.items()] + ["init"]
    lines += ["clock", f"step 0.0001 {steps}", "clock"]
    return "\n".join(lines + ["free"]) + "\n"


def run_once(command, env, steps, v):
    r = subprocess.run(command, input=script(v, steps), capture_output=True, text=True, env=env)
    if r.returncode != 0 or f"status step 0 after {steps}" not in r.stdout:
        raise SystemExit(f"{command[0]} failed: {r.stdout[-500:]} {r.stderr[-1000:]}")
    start, end = (float(l.split()[1]) for l in r.stdout.splitlines() if l.startswith("clock "))
    return end - start


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=200_000)
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args()
    v = Vars(3)
    per_step = {}
    for folder, file, row in binaries(3):
        if row["runner"] == "read":
            continue
        command, env = launcher(row["runner"], master(row["runner"]))
        command = command + ["3", host_path(row["runner"], library(3, folder, file)), v.token]
        per_step[folder] = min(run_once(command, env, a.steps, v) for _ in range(a.repeats)) / a.steps
        print(f"{folder:16s} ({row['runner']:6s}): {per_step[folder] * 1e9:8.1f} ns/step")
    native = per_step["x86_64-linux"]
    print("ratios to x86_64 Linux native: " + ", ".join(
        f"{f} {t / native:.2f}" for f, t in per_step.items() if f != "x86_64-linux"))


if __name__ == "__main__":
    main()
