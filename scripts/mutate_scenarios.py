#!/usr/bin/env python3
"""Random-mutation run of the scenario loader through `simulate` and `run`.

For each shipped scenario, N mutations (default 500): half rewrite the
scenario's text (a line deleted, duplicated, cut, re-indented, a character
changed), half override one to three of its keys with --set (numbers scaled
or replaced by extremes, nan, inf, text, lists, empty values). Each mutated
case goes through `hybridnav simulate` and `hybridnav run`; every case must
end with exit code 0 and finite outputs (no nan or inf in the CSV files or
summary.json), or exit code 2 and exactly one line on stderr. Anything else
(exit 1, a crash, several lines, a non-finite output, a time-out) is listed.

Long scenarios are cut to their first --max-duration seconds of run (the
trajectory, anchors included, is still built whole), so that 500 mutations
take minutes, not days; mutations of run.* keys still apply on top.

    scripts/mutate_scenarios.py [--mutations N] [--seed S] [--program build/bin/hybridnav]
                                [--max-duration S] [--timeout S] [--out DIR] [SCENARIO...]
"""
import argparse
import json
import collections
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = ["lfbo_approach", "lfbo_flight", "schuler_check"]
NUMBER = re.compile(r"^-?\d+(\.\d*)?([eE][-+]?\d+)?$")
STRANGE = ["nan", "inf", "-inf", "", "abc", "1e400", "-1e400", "[1, 2]", "{}", "[]", "0x10", "1.5", "-0", "~",
           "true", "'quoted'", "2026-13-40T25:61:00", "1e-320", "{a: 1}", "[1e30, 1e30, 1e30]"]


def used_keys(program, scenario, workdir):
    """The scenario's keys and values, from config_used.yaml of a 1 s simulate."""
    out = os.path.join(workdir, "keys")
    subprocess.run([program, "simulate", "--quiet", "--out", out, "--scenario", scenario, "--set",
                    "run.duration_s=1"], check=True, capture_output=True)
    keys = {}
    with open(os.path.join(out, "config_used.yaml")) as f:
        for line in f:
            if line.startswith("#") or ": " not in line:
                continue
            key, value = line.rstrip("\n").split(": ", 1)
            keys[key] = value
    shutil.rmtree(out)
    return keys


def mutate_value(value, rng):
    if NUMBER.match(value):
        x = float(value)
        choice = rng.random()
        if choice < 0.5:
            factor = rng.choice([0.0, -1.0, 1e-3, 0.1, 0.5, 0.999, 1.001, 2.0, 10.0, 1e3, 1e6, 1e9, -1e9])
            y = x * factor if x != 0 else factor
            return repr(int(y)) if value.lstrip("-").isdigit() and abs(y) < 1e15 else repr(y)
        if choice < 0.8:
            return repr(rng.choice([0, -1, 1, 1e-9, 1e308, -1e308, 2 ** 63, 4294967296, 0.001, 86400, 1e7]))
        return rng.choice(STRANGE)
    if value.startswith("["):
        items = [v.strip() for v in value.strip("[]").split(",")]
        choice = rng.random()
        if choice < 0.3:
            items = items[:-1] if len(items) > 1 else items + items
        else:
            k = rng.randrange(len(items))
            items[k] = mutate_value(items[k], rng)
        return "[" + ", ".join(items) + "]"
    return rng.choice(STRANGE + [value + "x", value.upper(), value[:-1], "on", "off", "A", "C-", "gps-l1", "level"])


def mutate_text(text, rng):
    lines = text.split("\n")
    k = rng.randrange(len(lines))
    kind = rng.randrange(6)
    if kind == 0:
        del lines[k]
    elif kind == 1:
        lines.insert(k, lines[k])
    elif kind == 2:
        lines[k] = lines[k][: rng.randrange(len(lines[k]) + 1)]
    elif kind == 3:
        lines[k] = " " * rng.choice([1, 2, 3, 4]) + lines[k]
    elif kind == 4 and lines[k]:
        p = rng.randrange(len(lines[k]))
        lines[k] = lines[k][:p] + rng.choice(":-{}[],#&*!|>'\"%@`0123456789.e ") + lines[k][p + 1:]
    else:
        return "\n".join(lines[: k + 1])  # truncated file
    return "\n".join(lines)


def outputs_finite(folder):
    bad = re.compile(r"(?<![a-z_])(nan|inf)(?![a-z_])", re.IGNORECASE)
    for name in os.listdir(folder):
        path = os.path.join(folder, name)
        if name == "summary.json":
            # Numbers only: a text value such as a scenario named "nan" is not a non-finite output.
            def refuse(token):
                raise ValueError(token)
            try:
                with open(path) as f:
                    json.load(f, parse_constant=refuse)
            except ValueError as e:
                return f"{name}: {e}"
            continue
        if not name.endswith(".csv"):
            continue
        with open(path) as f:
            header = f.readline().strip().split(",")
            # A sensor log (wss.csv, video.csv) writes nan where a value does not
            # exist (no innovation for a simulated or missed measurement): only the
            # rows the filter took or gated must be finite throughout.
            status = header.index("status") if name.endswith(".csv") and "status" in header else None
            for number, line in enumerate(f, 2):
                if status is not None:
                    fields = line.strip().split(",")
                    if len(fields) > status and fields[status] not in ("accepted", "gated"):
                        continue
                if bad.search(line):
                    return f"{name}:{number}: {line.strip()[:120]}"
    return None


def run_case(program, command, scenario, sets, out, timeout):
    args = [program, command, "--quiet", "--out", out, "--scenario", scenario]
    for s in sets:
        args += ["--set", s]
    start = time.monotonic()
    try:
        p = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return "timeout", f"no answer after {timeout} s", time.monotonic() - start
    elapsed = time.monotonic() - start
    err_lines = [l for l in p.stderr.split("\n") if l]
    if p.returncode == 2:
        return ("ok2", "", elapsed) if len(err_lines) == 1 else ("multiline", p.stderr[:300], elapsed)
    if p.returncode == 0:
        problem = outputs_finite(out)
        shutil.rmtree(out, ignore_errors=True)
        return ("ok0", "", elapsed) if problem is None else ("nonfinite", problem, elapsed)
    return f"exit{p.returncode}", p.stderr.strip()[:300], elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--mutations", type=int, default=500)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--program", default=os.path.join(ROOT, "build", "bin", "hybridnav"))
    parser.add_argument("--max-duration", type=float, default=120.0)
    parser.add_argument("--timeout", type=float, default=600.0)
    parser.add_argument("--out", default=None, help="folder for the failing cases (default: a temporary one)")
    parser.add_argument("scenarios", nargs="*", default=SCENARIOS)
    a = parser.parse_args()
    rng = random.Random(a.seed)
    work = a.out or tempfile.mkdtemp(prefix="hybridnav_mutate_")
    os.makedirs(work, exist_ok=True)
    failures = []
    totals = collections.Counter()
    for name in a.scenarios:
        scenario = name if os.path.exists(name) else os.path.join(ROOT, "assets", "scenarios", name + ".yaml")
        text = open(scenario).read()
        # Relative asset paths of the shipped scenario, made absolute for copies elsewhere.
        text = text.replace("../", os.path.join(ROOT, "assets") + "/")
        keys = used_keys(a.program, scenario, work)
        counts = collections.Counter()
        started = time.monotonic()
        for m in range(a.mutations):
            base = [f"run.duration_s={a.max_duration:g}"] if "flight" in name or "schuler" in name else []
            path = os.path.join(work, f"{name}_{m}.yaml")
            if m % 2 == 0:
                with open(path, "w") as f:
                    f.write(mutate_text(text, rng))
                sets = base
                what = "text"
            else:
                with open(path, "w") as f:
                    f.write(text)
                chosen = rng.sample(sorted(keys), rng.choice([1, 1, 2, 3]))
                sets = base + [f"{k}={mutate_value(keys[k], rng)}" for k in chosen]
                what = "set " + " ".join(sets[len(base):])
            for command in ("simulate", "run"):
                out = os.path.join(work, f"out_{name}_{m}_{command}")
                verdict, detail, elapsed = run_case(a.program, command, path, sets, out, a.timeout)
                counts[verdict] += 1
                totals[verdict] += 1
                if verdict not in ("ok0", "ok2"):
                    failures.append((name, m, command, what, verdict, detail))
                    print(f"FAIL {name} #{m} {command} ({what}): {verdict}: {detail}", flush=True)
            if verdict in ("ok0", "ok2"):
                os.remove(path)
        print(f"{name}: {a.mutations} mutations x (simulate, run) in {time.monotonic() - started:.0f} s: "
              + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())), flush=True)
    print("total: " + ", ".join(f"{k} {v}" for k, v in sorted(totals.items())))
    print(f"{len(failures)} failing cases" + (f" (inputs kept in {work})" if failures else ""))
    if not failures and not a.out:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
