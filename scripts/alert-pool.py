#!/usr/bin/env python3
"""Pools `ascent eval --alerts --json` outputs into the tables of docs/EVAL.md ("Alerts").

    python3 scripts/alert-pool.py [--curve] NAME=FILE.json [NAME=FILE.json ...]

Per system and level (`any`: every alert listed; `advisory`, `caution`: the pairs whose tier,
held ones included, is at least that), over all the files: the losses of separation not warned
at least 30 s ahead, nuisance alerted pair-updates per hour (followed by no loss within the
system's look-ahead) and all alerted pair-updates per hour, then each file's `not warned/losses,
nuisance per hour`. With --curve (files of `eval --alerts --sweep`): the operating curves held
by the tiers, pooled the same way. Hours weight the per-hour rates.
"""
import argparse
import collections
import json
import sys

LEVELS = ("any", "advisory", "caution")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--curve", action="store_true")
    ap.add_argument("files", nargs="+", help="NAME=FILE.json")
    a = ap.parse_args(argv)
    runs = []
    for f in a.files:
        name, _, path = f.partition("=")
        if not path:
            sys.exit(f"{f}: expected NAME=FILE.json")
        with open(path, encoding="utf-8") as fh:
            runs.append((name, json.load(fh)["evaluation"]))
    rows = collections.OrderedDict()
    for name, e in runs:
        h = e["hours"]
        items = []
        if a.curve:
            for p in e["curve"]:
                if p["held"]:
                    key = (p["source"], f'{p["rule"]["within_s"]:.0f} s', f'{p["rule"]["threshold"]:.2f}')
                    items.append((key, p))
        else:
            for s in e["systems"]:
                for level, sc in s["levels"]:
                    if level in LEVELS:
                        items.append(((s["name"], level), sc))
        for key, sc in items:
            r = rows.setdefault(key, [0, 0, 0.0, 0.0, 0.0, []])
            r[0] += sc["losses"]
            r[1] += sc["not_warned_30_s"]
            r[2] += sc["nuisance_per_hour"] * h
            r[3] += sc["alerted_pair_updates_per_hour"] * h
            r[4] += h
            r[5].append(f'{name} {sc["not_warned_30_s"]}/{sc["losses"]}, {sc["nuisance_per_hour"]:.0f}')
    head = ("source | look-ahead | threshold" if a.curve else "system | level")
    print(f"| {head} | not warned 30 s ahead | nuisance per hour | alerts per hour | per set (not warned, nuisance per hour) |")
    print("|" + " --- |" * (len(head.split("|")) + 4))
    for key, r in rows.items():
        hours = max(r[4], 1e-9)
        print(f"| {' | '.join(key)} | {r[1]} of {r[0]} | {r[2] / hours:.1f} | {r[3] / hours:.1f} | {'; '.join(r[5])} |")


if __name__ == "__main__":
    main()
