# shellcheck shell=bash
# Helpers shared by the benchmark drivers (bench/cases/*): sourced, not run. bash + awk, and
# python3 for writing the JSON result (bench/lib/result_json.py).
#
# A driver's life: bench_init CASE TOPIC TITLE "$@" (common options; the rest in bench_args),
# its own options from bench_args, bench_start BUILD_DIR, bench_dry_run "what it runs",
# measurements reported with bench_row / bench_ratio / bench_note (or bench_skip), bench_finish.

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

# Common options of every driver, handled here; the driver's own are left in bench_args:
#   --out FILE   the JSON result (default: BUILD_DIR/bench-results/CASE.json)
#   --quick      fewer repeats and smaller problems: a check that it runs, not figures to quote
#   --dry-run    check the options and the programs, print what would run, measure nothing
#   -h, --help   the comment block at the top of the driver
bench_init() {
  bench_case=$1 bench_topic=$2 bench_title=$3
  shift 3
  bench_argv=() bench_args=() bench_quick=0 bench_dry=0 bench_out=""
  bench_started=$(date +%s)
  while [[ $# -gt 0 ]]; do
    case $1 in
      --out) bench_out=${2:?--out needs a file}; shift ;;
      --quick) bench_quick=1; bench_argv+=("$1") ;;
      --dry-run) bench_dry=1 ;;
      -h | --help)
        awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "$0"
        printf '\nCommon options: --out FILE (JSON result; default BUILD_DIR/bench-results/%s.json),\n' "$bench_case"
        printf '  --quick (a short run), --dry-run (check and print the plan), -h/--help.\n'
        exit 0
        ;;
      *) bench_args+=("$1") bench_argv+=("$1") ;;
    esac
    shift
  done
}

# Opens the result of a run in BUILD_DIR: machine facts, date, command (without --out),
# pneumo's commit.
bench_start() {
  local build=$1 root
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  [[ -n $bench_out ]] || bench_out=$build/bench-results/$bench_case.json
  bench_records=$(mktemp "${TMPDIR:-/tmp}/pneumo-bench-$bench_case.XXXXXX")
  # A driver that stops early leaves no scratch file (bench_finish removes it otherwise).
  trap 'rm -f "$bench_records"' EXIT
  local commit
  commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
  # Local changes to what the figures depend on (not the docs) mark the commit.
  [[ -n $(git -C "$root" status --porcelain --untracked-files=no -- . ":!docs" ":!*.md" ":!bench/results" 2>/dev/null) ]] && commit+="+changes"
  {
    printf 'meta\tcase\t%s\nmeta\ttopic\t%s\nmeta\ttitle\t%s\n' "$bench_case" "$bench_topic" "$bench_title"
    printf 'meta\tcommand\t%s\n' "bench/cases/$bench_case${bench_argv[*]:+ ${bench_argv[*]}}"
    printf 'meta\tdate\t%s\n' "$(date -u '+%Y-%m-%d %H:%M UTC')"
    printf 'meta\tquick\t%s\n' "$bench_quick"
    printf 'meta\tcommit\t%s\n' "$commit"
    printf 'meta\tmachine.nproc\t%s\n' "$(nproc)"
    printf 'meta\tmachine.cpu\t%s\n' "$(awk -F': ' '/^model name/ { print $2; exit }' /proc/cpuinfo)"
    printf 'meta\tmachine.nice\t%s\n' "$(nice)"
    printf 'meta\tmachine.load_start\t%s\n' "$(cut -d' ' -f1 /proc/loadavg)"
  } >"$bench_records"
}

# In --dry-run mode: prints the plan and ends the driver (status 0), measuring nothing.
bench_dry_run() {
  [[ $bench_dry -eq 1 ]] || return 0
  printf '%s (dry run): %s\n' "$bench_case" "$*"
  printf 'result would go to %s\n' "$bench_out"
  rm -f "$bench_records"
  exit 0
}

# A row of table TABLE: bench_row TABLE key=value ... (columns in this order; "-" is empty).
bench_row() {
  local table=$1 line
  shift
  line="row"$'\t'"$table"
  for cell in "$@"; do line+=$'\t'"$cell"; done
  printf '%s\n' "$line" >>"$bench_records"
}

# A ratio against the baseline run in the same driver: bench_ratio NAME VALUE BASELINE.
bench_ratio() { printf 'ratio\t%s\t%s\t%s\n' "$1" "$2" "$3" >>"$bench_records"; }

# A sentence printed under the case in docs/PERFORMANCE.md.
bench_note() { printf 'note\t%s\n' "$*" >>"$bench_records"; }

# Writes the JSON result (status ok, or the one given) and the case's section of the report.
bench_finish() {
  local status=${1:-ok} root
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  printf 'meta\tstatus\t%s\nmeta\tmachine.load_end\t%s\nmeta\telapsed_s\t%s\n' "$status" \
    "$(cut -d' ' -f1 /proc/loadavg)" "$(($(date +%s) - bench_started))" >>"$bench_records"
  mkdir -p "$(dirname "$bench_out")"
  python3 "$root/bench/lib/result_json.py" "$bench_records" "$bench_out"
  rm -f "$bench_records"
  python3 "$root/tools/perf-report" --section "$bench_out" && echo || true
  echo "wrote $bench_out" >&2
}

# Ends a driver whose program or peer is missing: the result says why, status 0.
bench_skip() {
  if [[ $bench_dry -eq 1 ]]; then
    printf '%s (dry run): would be skipped: %s\n' "$bench_case" "$*"
    rm -f "$bench_records"
    exit 0
  fi
  bench_note "skipped: $*"
  echo "$bench_case: skipped: $*" >&2
  bench_finish skipped
  exit 0
}

# The full run's value, or the quick one under --quick: repeats_for FULL QUICK.
repeats_for() { if [[ $bench_quick -eq 1 ]]; then echo "$2"; else echo "$1"; fi; }
