# Largest error of a solution against a reference CSV, each column scaled by its largest
# magnitude in the reference: max over rows and columns of |x - x_ref| / max_t |x_ref|.
# usage: awk -f max_error.awk REFERENCE.csv SOLUTION.csv -> "<error> <worst column>" or "n/a (why)".
# Columns are matched by name (the solution may have more), rows by position (times checked).
function trim(s) { gsub(/^[ \t"]+|[ \t"\r]+$/, "", s); return s }
function abs(x) { return x < 0 ? -x : x }
function fail(why) { print "n/a (" why ")"; failed = 1; exit }
BEGIN { FS = "," }
FNR == 1 {
  file++
  for (i = 1; i <= NF; i++) col[file, trim($i)] = i
  if (file == 1) {
    ncol = NF
    for (i = 1; i <= NF; i++) name[i] = trim($i)
  } else {
    for (i = 1; i <= ncol; i++) if (!((2, name[i]) in col)) fail("no column " name[i])
  }
  next
}
NF == 0 { next }
file == 1 {
  rows++
  for (i = 1; i <= ncol; i++) {
    ref[rows, i] = $i + 0
    if (abs($i) > scale[i]) scale[i] = abs($i)
  }
  next
}
{
  r++
  if (r > rows) fail("more rows than the reference")
  t = $(col[2, name[1]])
  if (abs(ref[r, 1] - t) > 1e-9 * (1 + abs(ref[r, 1]))) fail("row " r " is at t=" t " instead of " ref[r, 1])
  for (i = 2; i <= ncol; i++) {
    d = abs($(col[2, name[i]]) - ref[r, i]) / (scale[i] > 0 ? scale[i] : 1)
    if (d >= worst) { worst = d; which = name[i] }
  }
}
END {
  if (failed) exit
  if (r != rows) { print "n/a (" r " rows, reference " rows ")"; exit }
  printf "%.3e %s\n", worst, which
}
