#!/usr/bin/env python3
"""Writes one benchmark driver's result as JSON: result_json.py RECORDS OUT.

RECORDS is the tab-separated file the driver filled through bench/common.sh (bench_start,
bench_row, bench_ratio, bench_note, bench_skip, bench_finish); each line is a kind followed by
fields:
  meta   KEY VALUE               one fact of the run (case, topic, title, command, date, ...)
  row    TABLE KEY=VALUE ...     one row of a result table, columns in the order given
  ratio  NAME VALUE BASELINE     a ratio against the baseline run in the same driver
  note   TEXT                    a sentence the report prints under the case
Numbers are written as JSON numbers, "-" and "" as null, everything else as strings.
"""
import json
import re
import sys

NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def value(text):
    if text in ("-", "", "nan", "n/a"):
        return None
    if NUMBER.match(text):
        number = float(text)
        return int(number) if re.match(r"^[-+]?\d+$", text) and abs(number) < 2**53 else number
    return text


def main():
    if len(sys.argv) != 3:
        print(__doc__.splitlines()[0], file=sys.stderr)
        return 2
    result = {"case": None, "topic": None, "title": None, "status": "ok", "command": None,
              "machine": {}, "tables": {}, "ratios": [], "notes": []}
    with open(sys.argv[1], encoding="utf-8") as records:
        for line in records:
            fields = line.rstrip("\n").split("\t")
            kind = fields[0]
            if kind == "meta":
                key, text = fields[1], fields[2] if len(fields) > 2 else ""
                target = result
                if key.startswith("machine."):
                    target, key = result["machine"], key[len("machine."):]
                target[key] = value(text) if key not in ("command", "title", "date") else text
            elif kind == "row":
                row = {}
                for cell in fields[2:]:
                    name, _, text = cell.partition("=")
                    row[name] = value(text)
                result["tables"].setdefault(fields[1], []).append(row)
            elif kind == "ratio":
                result["ratios"].append({"name": fields[1], "value": value(fields[2]),
                                         "baseline": fields[3] if len(fields) > 3 else ""})
            elif kind == "note":
                result["notes"].append(fields[1])
    with open(sys.argv[2], "w", encoding="utf-8") as out:
        json.dump(result, out, indent=1)
        out.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
