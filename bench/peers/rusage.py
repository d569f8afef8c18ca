#!/usr/bin/env python3
"""Runs a command and reports its whole-process cost: rusage.py OUT_FILE COMMAND [ARGS...].

Appends "wall_ms=<w> cpu_ms=<user+system> rss_kb=<peak>" to OUT_FILE (getrusage of the child,
microsecond resolution; wall from a monotonic clock around fork and wait). The command's
stdout and stderr pass through; the exit status is the command's.
"""
import os
import resource
import subprocess
import sys
import time


def main():
    if len(sys.argv) < 3:
        print(__doc__.splitlines()[0], file=sys.stderr)
        return 2
    start = time.perf_counter()
    status = subprocess.call(sys.argv[2:])
    wall = (time.perf_counter() - start) * 1e3
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(sys.argv[1], "a", encoding="utf-8") as out:
        out.write(f"wall_ms={wall:.3f} cpu_ms={(usage.ru_utime + usage.ru_stime) * 1e3:.3f} "
                  f"rss_kb={usage.ru_maxrss}\n")
    return status


if __name__ == "__main__":
    sys.exit(main() if os.name == "posix" else 2)
