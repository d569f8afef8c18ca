# shellcheck shell=bash
# Helpers shared by the benchmark scripts (run_bench.sh, run_events_bench.sh, run_scaling.sh):
# sourced, not run. bash + awk only.

# Value of key=value in a line of "key=value" words.
field() {
  awk -v key="$2" '{
    for (i = 1; i <= NF; i++) if (index($i, key "=") == 1) { print substr($i, length(key) + 2); exit }
  }' <<<"$1"
}

# Solve time of a pneumo or hand-written stats line: simulate_ms minus write_ms, the time spent
# formatting and writing CSV rows (the peers write their CSV outside their timing).
solve_of() {
  awk -v s="$(field "$1" simulate_ms)" -v w="$(field "$1" write_ms)" 'BEGIN { printf "%.3f\n", s - w }'
}

# Median of the arguments.
median() {
  printf '%s\n' "$@" | sort -g | awk '
    { v[NR] = $1 }
    END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}

# Largest relative differences between two CSVs (hand-written first), columns matched by name
# and rows by position: prints "<final row> <all rows> <worst column>", or "n/a (reason)".
compare_csv() {
  awk -F, '
    function trim(s) { gsub(/^[ \t"]+|[ \t"\r]+$/, "", s); return s }
    function abs(x) { return x < 0 ? -x : x }
    function fail(why) { print "n/a (" why ")"; failed = 1; exit }
    FNR == 1 {
      file++
      for (i = 1; i <= NF; i++) col[file, trim($i)] = i
      if (file == 1) { ncol = NF; for (i = 1; i <= NF; i++) name[i] = trim($i) }
      else {
        if (!((2, "time") in col)) fail("no time column in pneumo CSV")
        for (i = 2; i <= ncol; i++) if (!((2, name[i]) in col)) fail("pneumo CSV lacks " name[i])
      }
      next
    }
    NF == 0 { next }
    file == 1 { rows++; row[rows] = $0; next }
    {
      r++
      if (r > rows) fail("pneumo CSV has more rows")
      split(row[r], a, ",")
      t = $(col[2, "time"])
      if (abs(a[1] - t) > 1e-9 * (1 + abs(a[1]))) fail("row " r " is at t=" t " instead of " a[1])
      last = 0
      for (i = 2; i <= ncol; i++) {
        x = a[i] + 0; y = $(col[2, name[i]]) + 0
        scale = abs(x) > abs(y) ? abs(x) : abs(y)
        d = scale > 0 ? abs(x - y) / scale : 0
        if (d > last) last = d
        if (d >= worst) { worst = d; which = name[i] }
      }
    }
    END {
      if (failed) exit
      if (r == 0) { print "n/a (empty pneumo CSV)"; exit }
      if (r != rows) { print "n/a (pneumo CSV has " r " rows, hand-written " rows ")"; exit }
      printf "%.2e %.2e %s\n", last, worst, which
    }' "$1" "$2"
}

# Ratio a/b with three significant digits, or "-" when either is missing.
ratio() {
  awk -v a="$1" -v b="$2" 'BEGIN {
    if (a == "-" || b == "-" || b + 0 == 0) print "-"; else printf "%.3g\n", a / b
  }'
}
