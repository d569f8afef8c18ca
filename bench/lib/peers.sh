# shellcheck shell=bash
# The peer comparison shared by bench/cases/peers-{tank,chain,muscle,knee,growth}: sourced by a
# driver after bench_init, with peers_case set to the case. pneumo against the tools a user would
# pick instead, in one run on one machine: the same models written by hand for GNU Octave
# (ode15s, ode15i) and SciPy (solve_ivp with BDF, Radau, LSODA), and the hand-written C++ IDA +
# KLU programs of bench/handwritten (as written, with SUNDIALS' vector kernels, and as
# C++/IDA+KLU/pn-kern with pneumo's), each over a ladder of tolerances (work-precision), and
# every tool's time at pneumo's accuracy by log-log interpolation of its ladder (equal accuracy).
# The growth case: the cost growth of the volume chain for n = 1, 10, 100, 1000.
# Builds nothing itself. A peer that is not installed is skipped, and the result says so.
#
# Options (the drivers' --help lists those of their case):
#   BUILD_DIR          CMake build directory with pneumo and bench_{tank,chain}_handwritten
#                      (and bench_knee_openloop_handwritten for the knee)
#   --repeats N        timed runs per tool, tolerance and case; medians (default: 3; quick: 1)
#   --rtols "R ..."    tolerance ladder of the tank and chain (default: 1e-3 .. 1e-9)
#   --muscle-rtols "R ..."  ladder of the muscle rig (default: 1e-4 .. 1e-8)
#   --muscle-repeats N timed runs of the peers on the muscle rig (default: 3; medians)
#   --knee-rtols "R ..."  ladder of the knee rig (default: 1e-4 .. 1e-8)
#   --knee-repeats N   timed runs of the peers on the knee rig (default: 3; medians)
#   --knee-stop S      simulated time of the knee rig (default: 5, the experiment's)
#   --headline R       pneumo's tolerance for the equal-accuracy ratios (default: 1e-6)
#   --chain-n N        volumes of the chain case (default: 50)
#   --sizes "N ..."    chain sizes of the growth case (default: "1 10 100 1000")
#   --growth-repeats N runs per size and tool in the growth case; medians (default: 3)
#   --install          apt-get install octave and python3-scipy when they are missing
#   --keep             keep the working directory (models, CSVs, raw results)
#   --compile          run pneumo with simulate --compile (native residual, Jacobian and root
#                      functions; compiled once per model into the working directory's cache,
#                      outside the timed simulation)
# Quick mode: one repeat, ladders 1e-4 and 1e-6, the knee over 1 s, growth sizes 1 and 10.
# Environment: PNEUMO (pneumo binary), PYTHON (default /usr/bin/python3, Debian's, which has
# python3-scipy), OCTAVE (default octave-cli).
# Exit status: 0 ok, 1 a program is missing or failed, 3 a solution disagrees with the reference.
set -euo pipefail

peers_dir=$root/bench/peers
pneumo_flags=()
build=build repeats=3 rtols="1e-3 1e-4 1e-5 1e-6 1e-7 1e-8 1e-9" headline=1e-6 chain_n=50
muscle_rtols="1e-4 1e-5 1e-6 1e-7 1e-8" muscle_repeats=3
knee_rtols="1e-4 1e-5 1e-6 1e-7 1e-8" knee_repeats=3 knee_stop=5
sizes="1 10 100 1000" growth_repeats=3 install=0 keep=0
if [[ $bench_quick -eq 1 ]]; then
  repeats=1 rtols="1e-4 1e-6" muscle_rtols="1e-4 1e-6" muscle_repeats=1 knee_rtols="1e-4 1e-6"
  knee_repeats=1 knee_stop=1 sizes="1 10" growth_repeats=1
fi
# This driver's case: one of tank, chain, muscle and knee (work-precision), or growth.
if [[ $peers_case == growth ]]; then cases="" growth=1 accuracy=0; else cases=$peers_case growth=0 accuracy=1; fi
python=${PYTHON:-/usr/bin/python3}
octave=${OCTAVE:-octave-cli}
# atol per unit of nominal is rtol/100 on every side (pneumo scales it by each nominal).
atol_factor=1e-2
# References: the hand-written C++ at rtol 1e-12 (tank, chain), pneumo at 1e-10 (muscle, knee:
# the knee's C++ stops on IDA's default 500 steps per output interval beyond 1e-9, so it is the
# cross-check, at 1e-9).
ref_rtol=1e-12 muscle_ref_rtol=1e-10 knee_ref_rtol=1e-10 knee_hw_check_rtol=1e-9

die() {
  echo "$bench_case: $*" >&2
  exit 1
}
set -- "${bench_args[@]}"
while [[ $# -gt 0 ]]; do
  case $1 in
    --repeats) repeats=${2:?--repeats needs a value}; shift ;;
    --rtols) rtols=${2:?--rtols needs a value}; shift ;;
    --muscle-rtols) muscle_rtols=${2:?--muscle-rtols needs a value}; shift ;;
    --muscle-repeats) muscle_repeats=${2:?--muscle-repeats needs a value}; shift ;;
    --knee-rtols) knee_rtols=${2:?--knee-rtols needs a value}; shift ;;
    --knee-repeats) knee_repeats=${2:?--knee-repeats needs a value}; shift ;;
    --knee-stop) knee_stop=${2:?--knee-stop needs a value}; shift ;;
    --headline) headline=${2:?--headline needs a value}; shift ;;
    --chain-n) chain_n=${2:?--chain-n needs a value}; shift ;;
    --sizes) sizes=${2:?--sizes needs a value}; shift ;;
    --growth-repeats) growth_repeats=${2:?--growth-repeats needs a value}; shift ;;
    --install) install=1 ;;
    --keep) keep=1 ;;
    --compile) pneumo_flags=(--compile) ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) build=$1 ;;
  esac
  shift
done
[[ $repeats =~ ^[1-9][0-9]*$ ]] || die "--repeats must be a positive integer"
[[ $muscle_repeats =~ ^[1-9][0-9]*$ ]] || die "--muscle-repeats must be a positive integer"
[[ $knee_repeats =~ ^[1-9][0-9]*$ ]] || die "--knee-repeats must be a positive integer"
if ! [[ $knee_stop =~ ^[0-9]+([.][0-9]+)?$ ]] || ! awk -v s="$knee_stop" 'BEGIN { exit !(s >= 0.005) }'; then
  die "--knee-stop must be a number of seconds, at least one output interval (0.005)"
fi
[[ $growth_repeats =~ ^[1-9][0-9]*$ ]] || die "--growth-repeats must be a positive integer"
[[ $chain_n =~ ^[1-9][0-9]*$ ]] || die "--chain-n must be a positive integer"
[[ " $rtols " == *" $headline "* ]] || die "--headline $headline must be one of --rtols ($rtols)"
[[ " $muscle_rtols " == *" $headline "* ]] || die "--headline $headline must be one of --muscle-rtols"
[[ " $knee_rtols " == *" $headline "* ]] || die "--headline $headline must be one of --knee-rtols"
for c in $cases; do
  [[ $c == tank || $c == chain || $c == muscle || $c == knee ]] ||
    die "unknown case '$c' (tank, chain, muscle, knee)"
done
[[ -d $build ]] || die "build directory '$build' does not exist"
build=$(cd "$build" && pwd)
bench_start "$build"

# Programs under test.
pneumo=${PNEUMO:-$build/engine/cli/pneumo}
hw_tank=$build/bench/handwritten/bench_tank_handwritten
hw_chain=$build/bench/handwritten/bench_chain_handwritten
for exe in "$pneumo" "$hw_tank" "$hw_chain"; do
  [[ -x $exe ]] || die "$exe not found; build it with:
  cmake --build $build --target pneumo bench_tank_handwritten bench_chain_handwritten"
done
hw_knee=$build/bench/handwritten/bench_knee_openloop_handwritten
if [[ " $cases " == *" knee "* && $accuracy -eq 1 ]]; then
  [[ -x $hw_knee ]] || die "$hw_knee not found; build it with:
  cmake --build $build --target bench_knee_openloop_handwritten"
fi
"$python" -c 'import resource' 2>/dev/null ||
  die "'$python' not found: it measures whole-process CPU time and memory (set PYTHON=...)"

# Peers: Debian's octave and python3-scipy, installed on request.
have_scipy() { "$python" -c 'import scipy.integrate, scipy.sparse' 2>/dev/null; }
have_octave() { command -v "$octave" >/dev/null 2>&1; }
if [[ $install -eq 1 ]] && ! { have_scipy && have_octave; }; then
  as_root=()
  [[ $(id -u) -ne 0 ]] && as_root=(sudo)
  echo "installing octave and python3-scipy (Debian packages)"
  DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends \
    octave python3-scipy >/dev/null
fi
peers=()
if have_scipy; then
  peers+=(scipy/BDF scipy/Radau scipy/LSODA)
  scipy_version=$("$python" -c 'import scipy; print(scipy.__version__)')
else
  bench_note "SciPy skipped: '$python' cannot import scipy (apt-get install python3-scipy, or run with --install)."
  echo "SKIP SciPy: '$python' cannot import scipy" >&2
fi
if have_octave; then
  peers+=(octave/ode15s octave/ode15i)
  octave_version=$("$octave" --version | awk 'NR == 1 { print $NF }')
else
  bench_note "Octave skipped: '$octave' not found (apt-get install octave, or run with --install)."
  echo "SKIP Octave: '$octave' not found" >&2
fi

bench_dry_run "${cases:-growth}: pneumo, the hand-written C++${peers[*]:+ and ${peers[*]}}; $repeats repeat(s)"
work=$(mktemp -d "${TMPDIR:-/tmp}/pneumo-peers.XXXXXX")
# simulate --compile keeps its shared objects here.
export PNEUMO_CACHE=$work/cache
if [[ $keep -eq 1 ]]; then echo "working directory: $work"; else trap 'rm -rf "$work" "$bench_records"' EXIT; fi
results=$work/results.txt
: >"$results"
status=0

# atol per unit of nominal for a relative tolerance.
atol_of() { awk -v r="$1" -v f="$atol_factor" 'BEGIN { printf "%.3g\n", r * f }'; }
# Comma-separated "pattern with %d" for 1..n, or the single name.
column_names() {
  if [[ $2 == *%d* ]]; then
    awk -v n="$1" -v p="$2" 'BEGIN { for (i = 1; i <= n; i++) printf "%s" p, (i > 1 ? "," : ""), i }'
  else
    printf '%s' "$2"
  fi
}
# Largest error against the reference CSV, each column scaled by its largest magnitude.
error_of() {
  local line
  line=$(awk -f "$peers_dir/max_error.awk" "$1" "$2")
  if [[ $line == n/a* ]]; then
    echo "$bench_case: $2: $line" >&2
    echo nan
  else
    awk '{ print $1 }' <<<"$line"
  fi
}
# Runs a command under rusage.py; its report line goes to the file $1.
measured() {
  local report=$1
  shift
  : >"$report"
  "$python" "$peers_dir/rusage.py" "$report" "$@"
}

# Case definitions: NAME N V P0 P_UP P_DOWN STOP COLUMN-PATTERN (P_DOWN = nan: no exhaust).
case_tank="tank 1 1e-4 1e5 6e5 nan 1 tank.p"
case_chain="chain$chain_n $chain_n 1e-5 1e5 6e5 1e5 2 volume_%d.p"
interval=1e-3
muscle_model=$root/examples/pneumatics/MuscleLift.mo
muscle_vars=valve.x,valve.v,muscle.p,muscle.T,load.s,load.v
# Knee rig: output every 5 ms as its experiment annotation; knee angle and both pressures.
knee_model=$root/models/KneeRig/KneeRigOpenLoop.mo
knee_vars=rig.shank.phi,rig.flexor.p,rig.extensor.p knee_interval=5e-3

# Writes the pneumo models of a case: NAME.mo (library), NAME_flat.mo (flat equations) and, for
# a chain, NAME_T0.mo (library, three-way connections, the orifices' upstream temperature the
# constant T0 as in the peers' equations: useStreamTemperature = false) and NAME_2port.mo
# (library, Chambers.Volume with nPorts = 2: no three-way connections).
write_model() {
  local name=$1 n=$2 V=$3 p0=$4 p_up=$5 p_down=$6 stop=$7 names=volume
  if [[ $p_down == nan ]]; then
    # Tank charged from p_up: the tank is at port_a, the supply at port_b of the orifice.
    "$root/bench/models/gen_tank.sh" --V "$V" --p0 "$p0" --p-ambient "$p_up" --stop "$stop" \
      --interval "$interval" >"$work/$name.mo"
    names=tank
  else
    "$root/bench/models/gen_chain.sh" "$n" --V "$V" --p-start "$p0" --p-supply "$p_up" \
      --p-exhaust "$p_down" --stop "$stop" --interval "$interval" >"$work/$name.mo"
    "$root/bench/models/gen_chain.sh" "$n" --V "$V" --p-start "$p0" --p-supply "$p_up" \
      --p-exhaust "$p_down" --stop "$stop" --interval "$interval" --stream-temperature false \
      >"$work/${name}_T0.mo"
    "$root/bench/models/gen_chain.sh" "$n" --V "$V" --p-start "$p0" --p-supply "$p_up" \
      --p-exhaust "$p_down" --stop "$stop" --interval "$interval" --two-port >"$work/${name}_2port.mo"
  fi
  "$peers_dir/gen_flat_chain.sh" "$n" "$V" "$p0" "$p_up" "$p_down" "$stop" "$names" >"$work/${name}_flat.mo"
}

# Sets hw_argv to the command line of the hand-written C++: hw_cmd N V P0 P_UP P_DOWN STOP RTOL OUT.
hw_cmd() {
  local n=$1 V=$2 p0=$3 p_up=$4 p_down=$5 stop=$6 rtol=$7 out=$8
  local common=(--stop "$stop" --interval "$interval" --rtol "$rtol" --atol "$(atol_of "$rtol")" -o "$out")
  if [[ $p_down == nan ]]; then
    hw_argv=("$hw_tank" --V "$V" --p0 "$p0" --p-ambient "$p_up" "${common[@]}")
  else
    hw_argv=("$hw_chain" --N "$n" --V "$V" --p-start "$p0" --p-supply "$p_up" --p-exhaust "$p_down" "${common[@]}")
  fi
}

# Optional prefix that records the peak memory (GNU time, whose own footprint is small).
rss_timer=()
# Runs pneumo: pneumo_run MODEL VARS STOP INTERVAL RTOL OUT REPORT [rename] -> the stats line.
# "rename" turns the flat model's volume_<i>_p / tank_p columns into the dotted names.
pneumo_run() {
  local model=$1 vars=$2 stop=$3 dt=$4 rtol=$5 out=$6 report=$7 rename=${8:-}
  measured "$report" "${rss_timer[@]}" "$pneumo" simulate "$model" --stop "$stop" --interval "$dt" --rtol "$rtol" \
    --atol "$(atol_of "$rtol")" --vars "$vars" -o "$out" --stats "${pneumo_flags[@]}" 2>&1 >/dev/null | grep '^stats:'
  [[ $rename == rename ]] && sed -i '1s/_p\(,\|$\)/.p\1/g' "$out"
  return 0
}

# Command prefix of peer_run: empty, or rusage.py to measure the whole process.
runner=()
# Runs a peer over a ladder in one process: peer_run TOOL/METHOD CASE-WORDS... LADDER REPEATS PREFIX
# (CASE-WORDS = the 8 words of a case definition, "muscle" or "knee"). Prints the peer's lines.
peer_run() {
  local tool=${1%%/*} method=${1#*/}
  shift
  if [[ $1 == knee ]]; then
    local ladder=$2 reps=$3 prefix=$4
    if [[ $tool == scipy ]]; then
      "${runner[@]}" "$python" "$peers_dir/knee_openloop_scipy.py" --stop "$knee_stop" --interval "$knee_interval" \
        --rtols "${ladder// /,}" --atol-factor "$atol_factor" --method "$method" --repeats "$reps" --out-prefix "$prefix"
    else
      "${runner[@]}" "$octave" -q --no-init-file "$peers_dir/knee_openloop_octave.m" "$knee_stop" "$knee_interval" \
        "${ladder// /,}" "$atol_factor" "$method" "$reps" "$prefix" 2> >(grep -v 'execution_exception' >&2)
    fi
    return
  fi
  if [[ $1 == muscle ]]; then
    local ladder=$2 reps=$3 prefix=$4
    if [[ $tool == scipy ]]; then
      "${runner[@]}" "$python" "$peers_dir/muscle_lift_scipy.py" --rtols "${ladder// /,}" --atol-factor "$atol_factor" \
        --method "$method" --repeats "$reps" --out-prefix "$prefix"
    else
      # Octave prints a harmless "ignoring const execution_exception" on exit.
      "${runner[@]}" "$octave" -q --no-init-file "$peers_dir/muscle_lift_octave.m" 4 2e-3 "${ladder// /,}" \
        "$atol_factor" "$method" "$reps" "$prefix" 2> >(grep -v 'execution_exception' >&2)
    fi
    return
  fi
  local n=$2 V=$3 p0=$4 p_up=$5 p_down=$6 stop=$7 pattern=$8 ladder=$9 reps=${10} prefix=${11}
  if [[ $tool == scipy ]]; then
    local down=()
    [[ $p_down != nan ]] && down=(--p-down "$p_down")
    "${runner[@]}" "$python" "$peers_dir/chain_scipy.py" --n "$n" --V "$V" --p0 "$p0" --p-up "$p_up" "${down[@]}" \
      --stop "$stop" --interval "$interval" --rtols "${ladder// /,}" --atol-factor "$atol_factor" \
      --method "$method" --repeats "$reps" --out-prefix "$prefix" --names "$pattern"
  else
    "${runner[@]}" "$octave" -q --no-init-file "$peers_dir/chain_octave.m" "$n" "$V" "$p0" "$p_up" "$p_down" \
      4e-9 0.3 0.5 0.999 "$stop" "$interval" "${ladder// /,}" "$atol_factor" 1e5 \
      "$method" "$reps" "$prefix" "$pattern" 2> >(grep -v 'execution_exception' >&2)
  fi
}

# Appends "case tool rtol solve_ms solve_cpu_ms wall_ms cpu_ms error extra..." to the results.
# solve_ms: wall time measured inside the tool, without formatting and writing the CSV rows (the
# peers write them after their timing; pneumo and the C++ report that time as write_ms, subtracted
# by solve_of); solve_cpu_ms: CPU time of the solve (inside the peers; whole process minus a
# set-up-only run for pneumo and the C++, CSV included); wall_ms and cpu_ms: the whole process.
# Medians of the repeats.
record() { echo "$*" >>"$results"; }

# Solve CPU time: the median whole-process CPU of the full runs minus that of the same
# command stopped after one output interval (parse, compile, set-up): solve_cpu FULL SETUP.
solve_cpu() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; printf "%.3f\n", (d > 0 ? d : 0) }'; }

# Times pneumo (library and flat model) and the C++ on one rtol of a tank/chain case.
time_native() {
  local name=$1 n=$2 V=$3 p0=$4 p_up=$5 p_down=$6 stop=$7 pattern=$8 rtol=$9 ref=${10}
  local variant tool model vars rename k line out sims walls cpus readies setups variants=(library flat)
  [[ $p_down != nan ]] && variants+=(constant-temperature two-port)
  for variant in "${variants[@]}"; do
    tool=pneumo model=$work/$name.mo rename=""
    vars=$(column_names "$n" "$pattern")
    if [[ $variant == flat ]]; then
      tool="pneumo-flat" model=$work/${name}_flat.mo rename=rename vars=${vars//.p/_p}
    elif [[ $variant == constant-temperature ]]; then
      tool="pneumo-T0" model=$work/${name}_T0.mo
    elif [[ $variant == two-port ]]; then
      tool="pneumo-2port" model=$work/${name}_2port.mo
    fi
    sims=() walls=() cpus=() readies=()
    out=$work/${name}_${tool}_$rtol.csv
    setups=()
    for ((k = 0; k < repeats; k++)); do
      line=$(pneumo_run "$model" "$vars" "$stop" "$interval" "$rtol" "$out" "$work/usage" $rename) ||
        die "pneumo failed on $model"
      sims+=("$(solve_of "$line")") readies+=("$(field "$line" parse_to_ready_ms)")
      walls+=("$(field "$(cat "$work/usage")" wall_ms)") cpus+=("$(field "$(cat "$work/usage")" cpu_ms)")
      pneumo_run "$model" "$vars" "$interval" "$interval" "$rtol" "$work/setup.csv" "$work/usage" $rename >/dev/null
      setups+=("$(field "$(cat "$work/usage")" cpu_ms)")
    done
    record "$name $tool $rtol $(median "${sims[@]}") $(solve_cpu "$(median "${cpus[@]}")" "$(median "${setups[@]}")") $(median "${walls[@]}") $(median "${cpus[@]}") $(error_of "$ref" "$out") ready_ms=$(median "${readies[@]}") steps=$(field "$line" steps) dae=$(field "$line" dae_size)"
  done
  # The C++ with SUNDIALS' vector kernels, and with pneumo's (--pneumo-kernels).
  local kernels suffix
  for kernels in "" --pneumo-kernels; do
    sims=() walls=() cpus=() setups=() suffix=${kernels:+-kernels}
    out=$work/${name}_cxx${suffix}_$rtol.csv
    for ((k = 0; k < repeats; k++)); do
      hw_cmd "$n" "$V" "$p0" "$p_up" "$p_down" "$stop" "$rtol" "$out"
      line=$(measured "$work/usage" "${hw_argv[@]}" $kernels) ||
        die "hand-written program failed on $name"
      sims+=("$(solve_of "$line")")
      walls+=("$(field "$(cat "$work/usage")" wall_ms)") cpus+=("$(field "$(cat "$work/usage")" cpu_ms)")
      hw_cmd "$n" "$V" "$p0" "$p_up" "$p_down" "$interval" "$rtol" "$work/setup.csv"
      measured "$work/usage" "${hw_argv[@]}" $kernels >/dev/null
      setups+=("$(field "$(cat "$work/usage")" cpu_ms)")
    done
    record "$name C++/IDA+KLU${suffix:+/pn-kern} $rtol $(median "${sims[@]}") $(solve_cpu "$(median "${cpus[@]}")" "$(median "${setups[@]}")") $(median "${walls[@]}") $(median "${cpus[@]}") $(error_of "$ref" "$out") steps=$(field "$line" steps)"
  done
}

# Times every peer on a case: the ladder in one process (solve times inside the tool), then
# whole-process runs at the headline tolerance (start-up, set-up, solve and CSV output).
time_peers() {
  local name=$1 ladder=$2 reps=$3 ref=$4
  shift 4
  local peer prefix k line walls cpus rtol
  for peer in "${peers[@]}"; do
    prefix=$work/${name}_${peer/\//_}
    peer_run "$peer" "$@" "$ladder" "$reps" "$prefix" >"$prefix.log" ||
      { echo "$bench_case: $peer failed on $name" >&2; bench_note "$peer failed on $name."; status=1; continue; }
    walls=() cpus=()
    for ((k = 0; k < reps; k++)); do
      : >"$work/usage"
      runner=("$python" "$peers_dir/rusage.py" "$work/usage")
      peer_run "$peer" "$@" "$headline" 1 "${prefix}_whole" >/dev/null
      runner=()
      walls+=("$(field "$(cat "$work/usage")" wall_ms)") cpus+=("$(field "$(cat "$work/usage")" cpu_ms)")
    done
    local wall cpu
    wall=$(median "${walls[@]}") cpu=$(median "${cpus[@]}")
    while read -r line; do
      rtol=$(field "$line" rtol)
      local w=- c=- extra=""
      [[ $rtol == "$headline" ]] && w=$wall c=$cpu
      [[ $line == *nfev=* ]] && extra="nfev=$(field "$line" nfev) njev=$(field "$line" njev)"
      record "$name $peer $rtol $(field "$line" solve_ms) $(field "$line" solve_cpu_ms) $w $c $(error_of "$ref" "$(field "$line" csv)") $extra"
    done <"$prefix.log"
  done
}

# Work-precision runs of a tank or chain case.
accuracy_case() {
  local -a c
  read -r -a c <<<"$1"
  local name=${c[0]}
  write_model "${c[@]:0:7}"
  local ref=$work/${name}_ref.csv
  hw_cmd "${c[@]:1:6}" "$ref_rtol" "$ref"
  "${hw_argv[@]}" >/dev/null
  # Reference cross-check: pneumo at rtol 1e-10 against the hand-written C++ at 1e-12.
  pneumo_run "$work/$name.mo" "$(column_names "${c[1]}" "${c[7]}")" "${c[6]}" "$interval" 1e-10 \
    "$work/${name}_pn_tight.csv" "$work/usage" >/dev/null
  bench_note "Reference: the hand-written C++ at rtol $ref_rtol; pneumo at rtol 1e-10 differs from it by $(error_of "$ref" "$work/${name}_pn_tight.csv")."
  local rtol
  for rtol in $rtols; do
    time_native "${c[@]}" "$rtol" "$ref"
  done
  time_peers "$name" "$rtols" "$repeats" "$ref" "${c[@]}"
}

# Work-precision runs of the muscle rig (examples/pneumatics/MuscleLift.mo).
muscle_case() {
  local ref=$work/muscle_ref.csv line k rtol sims walls cpus readies out setups
  pneumo_run "$muscle_model" "$muscle_vars" 4 2e-3 "$muscle_ref_rtol" "$ref" "$work/usage" >/dev/null
  local check="SciPy absent"
  if [[ " ${peers[*]} " == *" scipy/Radau "* ]]; then
    peer_run scipy/Radau muscle "$muscle_ref_rtol" 1 "$work/muscle_radau_ref" >/dev/null
    check="SciPy Radau at rtol $muscle_ref_rtol differs from it by $(error_of "$ref" "$work/muscle_radau_ref_$muscle_ref_rtol.csv")"
  fi
  bench_note "Reference: pneumo at rtol $muscle_ref_rtol; $check."
  for rtol in $muscle_rtols; do
    sims=() walls=() cpus=() readies=()
    out=$work/muscle_pneumo_$rtol.csv
    setups=()
    for ((k = 0; k < repeats; k++)); do
      line=$(pneumo_run "$muscle_model" "$muscle_vars" 4 2e-3 "$rtol" "$out" "$work/usage") ||
        die "pneumo failed on $muscle_model"
      sims+=("$(solve_of "$line")") readies+=("$(field "$line" parse_to_ready_ms)")
      walls+=("$(field "$(cat "$work/usage")" wall_ms)") cpus+=("$(field "$(cat "$work/usage")" cpu_ms)")
      pneumo_run "$muscle_model" "$muscle_vars" 2e-3 2e-3 "$rtol" "$work/setup.csv" "$work/usage" >/dev/null
      setups+=("$(field "$(cat "$work/usage")" cpu_ms)")
    done
    record "muscle pneumo $rtol $(median "${sims[@]}") $(solve_cpu "$(median "${cpus[@]}")" "$(median "${setups[@]}")") $(median "${walls[@]}") $(median "${cpus[@]}") $(error_of "$ref" "$out") ready_ms=$(median "${readies[@]}") steps=$(field "$line" steps) dae=$(field "$line" dae_size)"
  done
  time_peers muscle "$muscle_rtols" "$muscle_repeats" "$ref" muscle
}

# Work-precision runs of the open-loop knee rig (models/KneeRig/KneeRigOpenLoop.mo): pneumo on
# the library model, the hand-written C++ (bench_knee_openloop_handwritten) and the peers.
knee_case() {
  local ref=$work/knee_ref.csv line k rtol sims walls cpus readies out setups hw_argv kernels suffix
  local dt=$knee_interval
  "$hw_knee" --check-jacobian >/dev/null || die "the knee's hand-written Jacobian does not match finite differences"
  pneumo_run "$knee_model" "$knee_vars" "$knee_stop" "$dt" "$knee_ref_rtol" "$ref" "$work/usage" >/dev/null
  "$hw_knee" --stop "$knee_stop" --interval "$dt" --rtol "$knee_hw_check_rtol" --atol "$(atol_of "$knee_hw_check_rtol")" \
    -o "$work/knee_cxx_check.csv" >/dev/null || die "the hand-written knee failed at rtol $knee_hw_check_rtol"
  local check
  check="C++ at rtol $knee_hw_check_rtol differs from it by $(error_of "$ref" "$work/knee_cxx_check.csv")"
  if [[ " ${peers[*]} " == *" scipy/Radau "* ]]; then
    peer_run scipy/Radau knee "$knee_ref_rtol" 1 "$work/knee_radau_ref" >/dev/null
    check+="; SciPy Radau at rtol $knee_ref_rtol by $(error_of "$ref" "$work/knee_radau_ref_$knee_ref_rtol.csv")"
  fi
  bench_note "Reference: pneumo at rtol $knee_ref_rtol, 0..$knee_stop s; $check."
  for rtol in $knee_rtols; do
    sims=() walls=() cpus=() readies=() setups=()
    out=$work/knee_pneumo_$rtol.csv
    for ((k = 0; k < repeats; k++)); do
      line=$(pneumo_run "$knee_model" "$knee_vars" "$knee_stop" "$dt" "$rtol" "$out" "$work/usage") ||
        die "pneumo failed on $knee_model"
      sims+=("$(solve_of "$line")") readies+=("$(field "$line" parse_to_ready_ms)")
      walls+=("$(field "$(cat "$work/usage")" wall_ms)") cpus+=("$(field "$(cat "$work/usage")" cpu_ms)")
      pneumo_run "$knee_model" "$knee_vars" "$dt" "$dt" "$rtol" "$work/setup.csv" "$work/usage" >/dev/null
      setups+=("$(field "$(cat "$work/usage")" cpu_ms)")
    done
    record "knee pneumo $rtol $(median "${sims[@]}") $(solve_cpu "$(median "${cpus[@]}")" "$(median "${setups[@]}")") $(median "${walls[@]}") $(median "${cpus[@]}") $(error_of "$ref" "$out") ready_ms=$(median "${readies[@]}") steps=$(field "$line" steps) dae=$(field "$line" dae_size)"
    for kernels in "" --pneumo-kernels; do
      sims=() walls=() cpus=() setups=() suffix=${kernels:+-kernels}
      out=$work/knee_cxx${suffix}_$rtol.csv
      for ((k = 0; k < repeats; k++)); do
        hw_argv=("$hw_knee" --interval "$dt" --rtol "$rtol" --atol "$(atol_of "$rtol")" $kernels)
        line=$(measured "$work/usage" "${hw_argv[@]}" --stop "$knee_stop" -o "$out") ||
          die "the hand-written program failed on the knee at rtol $rtol"
        sims+=("$(solve_of "$line")")
        walls+=("$(field "$(cat "$work/usage")" wall_ms)") cpus+=("$(field "$(cat "$work/usage")" cpu_ms)")
        measured "$work/usage" "${hw_argv[@]}" --stop "$dt" -o "$work/setup.csv" >/dev/null
        setups+=("$(field "$(cat "$work/usage")" cpu_ms)")
      done
      record "knee C++/IDA+KLU${suffix:+/pn-kern} $rtol $(median "${sims[@]}") $(solve_cpu "$(median "${cpus[@]}")" "$(median "${setups[@]}")") $(median "${walls[@]}") $(median "${cpus[@]}") $(error_of "$ref" "$out") steps=$(field "$line" steps)"
    done
  done
  time_peers knee "$knee_rtols" "$knee_repeats" "$ref" knee
}

# Solve time (column C of the results: 4 wall, 5 CPU) of a tool at error E, by log-log interpolation of its (error, time) points:
# prints "time mark" with mark "=" (interpolated), "<" (its loosest run is already more
# accurate: time is an upper bound) or ">" (never as accurate: its most accurate run's time).
time_at_error() {
  awk -v e="$1" -v name="$2" -v tool="$3" -v c="$4" '
    $1 == name && $2 == tool && $8 != "nan" && $8 > 0 && $c > 0 { n++; err[n] = $8; t[n] = $c }
    END {
      if (n == 0 || e <= 0) { print "- -"; exit }
      for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (err[j] < err[i]) {
        x = err[i]; err[i] = err[j]; err[j] = x; x = t[i]; t[i] = t[j]; t[j] = x }
      if (e > err[n]) { printf "%.4g <\n", t[n]; exit }
      if (e < err[1]) { printf "%.4g >\n", t[1]; exit }
      for (i = 1; i < n; i++) if (e >= err[i] && e <= err[i + 1]) {
        if (err[i + 1] == err[i]) { printf "%.4g =\n", t[i]; exit }
        f = (log(e) - log(err[i])) / (log(err[i + 1]) - log(err[i]))
        printf "%.4g =\n", exp(log(t[i]) + f * (log(t[i + 1]) - log(t[i]))); exit
      }
      printf "%.4g =\n", t[1]
    }' "$results"
}

# Equal-accuracy rows of every other tool of a case against pneumo run BASE (table
# "equal accuracy with BASE"); with a fourth argument also the summary ratios.
equal_accuracy() {
  local name=$1 base=$2 summary=${3:-} line ms scpu err wall cpu
  line=$(awk -v name="$name" -v b="$base" -v r="$headline" '$1 == name && $2 == b && $3 == r' "$results")
  [[ -n $line ]] || return 0
  read -r _ _ _ ms scpu wall cpu err _ <<<"$line"
  local table="at equal accuracy with $base at rtol $headline (error $err; solve $ms ms, $scpu ms CPU; whole process $cpu ms CPU); ratio = tool / $base"
  local tool at atc note w c tools
  read -r -a tools <<<"$(awk -v name="$name" '$1 == name && !seen[$2]++ { printf "%s ", $2 }' "$results")"
  for tool in "${tools[@]}"; do
    [[ $tool == "$base" ]] && continue
    read -r -a at <<<"$(time_at_error "$err" "$name" "$tool" 4)"
    read -r -a atc <<<"$(time_at_error "$err" "$name" "$tool" 5)"
    case ${at[1]} in
      "<") note="its loosest run is already more accurate: an upper bound" ;;
      ">") note="never that accurate on the ladder: its most accurate run" ;;
      *) note="-" ;;
    esac
    read -r w c <<<"$(awk -v name="$name" -v t="$tool" -v r="$headline" '$1 == name && $2 == t && $3 == r { print $6, $7 }' "$results")"
    bench_row "$table" "tool=$tool" "solve_ms=${at[0]}" "ratio=$(ratio "${at[0]}" "$ms")" \
      "solve_cpu_ms=${atc[0]}" "cpu_ratio=$(ratio "${atc[0]}" "$scpu")" "process_cpu_ms=${c:--}" \
      "process_ratio=$(ratio "${c:--}" "$cpu")" "note=$note"
    [[ -n $summary ]] && bench_ratio "$name: $tool / $base at equal accuracy (solve)" "$(ratio "${at[0]}" "$ms")" "$base at rtol $headline"
  done
  return 0
}

report_case() {
  local name=$1
  while read -r -a f; do
    local cells=("tool=${f[1]}" "rtol=${f[2]}" "solve_ms=${f[3]}" "solve_cpu_ms=${f[4]}" "process_ms=${f[5]}"
      "process_cpu_ms=${f[6]}" "error=${f[7]}")
    bench_row "work-precision" "${cells[@]}" "${f[@]:8}"
  done < <(awk -v name="$name" '$1 == name' "$results")
  bench_note "Work-precision: error = largest |x - x_ref| / max|x_ref| over all rows and columns; solve: measured inside the tool without writing the CSV text (the peers write it after their timing, pneumo and the C++ report it as write_ms and it is subtracted); solve_cpu for pneumo and the C++: whole process minus a run stopped after one output interval; process: the whole process, CSV included. atol = rtol/100 x nominal on every side."
  bench_note "Equal accuracy: each tool's solve time at the error of the base at rtol $headline, by log-log interpolation of its ladder; ratio above 1: the tool takes longer than pneumo."
  equal_accuracy "$name" pneumo summary
  equal_accuracy "$name" pneumo-flat
  equal_accuracy "$name" pneumo-T0 summary
  equal_accuracy "$name" pneumo-2port
  # Every solution must be close to the reference (loose tolerances included).
  local bad
  bad=$(awk -v name="$name" '$1 == name && ($8 == "nan" || $8 > 2e-2) { print $2 " " $3 }' "$results")
  if [[ -n $bad ]]; then
    echo "WARNING: $name: these runs disagree with the reference by more than 2e-2: $bad" >&2
    bench_note "DISAGREEMENT: these runs differ from the reference by more than 2e-2: $bad"
    status=3
  fi
}

bench_note "Tools: $("$pneumo" --version 2>&1 | head -1); SciPy ${scipy_version:-absent}; Octave ${octave_version:-absent}. Output every $interval s (tank, chain), 2e-3 s (muscle), $knee_interval s (knee)."

if [[ $accuracy -eq 1 ]]; then
  names=()
  for c in $cases; do
    case $c in
      tank) accuracy_case "$case_tank"; names+=(tank) ;;
      chain) accuracy_case "$case_chain"; names+=("chain$chain_n") ;;
      muscle) muscle_case; names+=(muscle) ;;
      knee) knee_case; names+=(knee) ;;
    esac
  done
  for name in "${names[@]}"; do report_case "$name"; done
fi

# Cost growth of the chain: compile (parse-to-ready), simulate, peak memory.
# Peak RSS in kB of the last command run under rss_timer, or nothing.
peak_kb() { [[ -s $work/rss ]] && field "$(tail -1 "$work/rss")" rss_kb; return 0; }
# growth_pneumo MODEL VARS OUT [rename] -> "ready sim steps cpu_ms rss_kb" (cpu_ms: whole process).
growth_pneumo() {
  local line
  line=$(pneumo_run "$1" "$2" 2 1e-2 1e-6 "$3" "$work/usage" "${4:-}")
  echo "$(field "$line" parse_to_ready_ms) $(solve_of "$line") $(field "$line" steps) $(field "$(cat "$work/usage")" cpu_ms) $(peak_kb) $(field "$line" dae_size)"
}
# Local exponent ln(b/a)/ln(n/m), or nothing for the first size.
exponent() {
  [[ -z $1 ]] && return 0
  awk -v a="$2" -v b="$4" -v m="$1" -v n="$3" 'BEGIN { if (a > 0 && b > 0) printf "%.2f", log(b / a) / log(n / m) }'
}
# Column-wise medians of lines of numbers (given as arguments, one line each).
column_medians() {
  printf '%s\n' "$@" | awk '
    { for (i = 1; i <= NF; i++) v[i, NR] = $i; if (NF > nf) nf = NF; n = NR }
    END {
      for (i = 1; i <= nf; i++) {
        m = 0
        for (r = 1; r <= n; r++) a[++m] = v[i, r] + 0
        for (x = 1; x <= m; x++) for (y = x + 1; y <= m; y++) if (a[y] < a[x]) { t = a[x]; a[x] = a[y]; a[y] = t }
        printf "%s%s", (i > 1 ? " " : ""), (m % 2 ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2)
      }
      print ""
    }'
}
mb() { awk -v k="$1" 'BEGIN { if (k == "") print "-"; else printf "%.1f", k / 1024 }'; }
# One table of a pneumo model's growth from growth.txt, a row per size: pneumo_growth_table
# TABLE READY SIM STEPS DAE RSS CPU EQS HW, the 1-based fields of those columns; EQS (the flat
# equation count) and HW (hand-written simulate time, for sim/hw) are 0 to leave the column out.
pneumo_growth_table() {
  local table=$1 ready=$2 sim=$3 steps=$4 dae=$5 rss=$6 cpu=$7 eqs=$8 hw=$9
  local -a names=(n) widths=(6) cells f prev=()
  [[ $eqs -gt 0 ]] && names+=(flat_eqs) widths+=(8)
  names+=(DAE ready_ms ready_exp sim_ms sim_exp steps us/step/n cpu_ms cpu_exp peak_MB) widths+=(6 10 6 10 6 7 9 10 6 8)
  [[ $hw -gt 0 ]] && names+=(sim/hw) widths+=(8)
  # One row of the table: the cells under the names.
  print_cells() {
    local i row=()
    for ((i = 0; i < ${#names[@]}; i++)); do row+=("${names[i]}=${cells[i]}"); done
    bench_row "$table" "${row[@]}"
  }
  while read -r -a f; do
    local n=${f[0]} r=${f[ready - 1]} t=${f[sim - 1]} st=${f[steps - 1]} c=${f[cpu - 1]}
    cells=("$n")
    [[ $eqs -gt 0 ]] && cells+=("${f[eqs - 1]}")
    cells+=("${f[dae - 1]}" "$r" "$(exponent "${prev[0]:-}" "${prev[1]:-}" "$n" "$r")" "$t"
      "$(exponent "${prev[0]:-}" "${prev[2]:-}" "$n" "$t")" "$st"
      "$(awk -v t="$t" -v s="$st" -v n="$n" 'BEGIN { printf "%.2f", t * 1e3 / s / n }')"
      "$c" "$(exponent "${prev[0]:-}" "${prev[3]:-}" "$n" "$c")" "$(mb "${f[rss - 1]:-}")")
    [[ $hw -gt 0 ]] && cells+=("$(ratio "$t" "${f[hw - 1]}")")
    print_cells
    prev=("$n" "$r" "$t" "$c")
  done <"$growth_file"
}

if [[ $growth -eq 1 ]]; then
  growth_file=$work/growth.txt
  : >"$growth_file"
  interval=1e-2
  [[ -x /usr/bin/time ]] && rss_timer=(/usr/bin/time -f "rss_kb=%M" -o "$work/rss")
  for n in $sizes; do
    write_model "g$n" "$n" 1e-5 1e5 6e5 1e5 2
    # awk reads all of the report, so that pneumo never writes into a closed pipe.
    eqs=$("$pneumo" check "$work/g$n.mo" | awk 'NR == 1 { for (i = 1; i < NF; i++) if ($(i + 1) ~ /^equations/) { print $i; break } }')
    vars=$(column_names "$n" volume_%d.p)
    # Medians over --growth-repeats runs of every column.
    lib=() flat=() hw=() two=()
    for ((k = 0; k < growth_repeats; k++)); do
      lib+=("$(growth_pneumo "$work/g$n.mo" "$vars" "$work/g${n}_pn.csv")")
      two+=("$(growth_pneumo "$work/g${n}_2port.mo" "$vars" "$work/g${n}_2port.csv")")
      flat+=("$(growth_pneumo "$work/g${n}_flat.mo" "${vars//.p/_p}" "$work/g${n}_flat.csv" rename)")
      hw_cmd "$n" 1e-5 1e5 6e5 1e5 2 1e-6 "$work/g${n}_hw.csv"
      line=$(measured "$work/usage" "${rss_timer[@]}" "${hw_argv[@]}")
      hw+=("$(solve_of "$line") $(field "$line" steps) $(peak_kb)")
    done
    read -r lib_ready lib_sim lib_steps lib_cpu lib_rss lib_dae <<<"$(column_medians "${lib[@]}")"
    read -r flat_ready flat_sim flat_steps flat_cpu flat_rss _ <<<"$(column_medians "${flat[@]}")"
    read -r hw_sim hw_steps hw_rss <<<"$(column_medians "${hw[@]}")"
    read -r two_ready two_sim two_steps two_cpu two_rss two_dae <<<"$(column_medians "${two[@]}")"
    scipy_ms=- oct_ms=-
    if [[ " ${peers[*]} " == *" scipy/BDF "* ]]; then
      scipy_ms=$(field "$(peer_run scipy/BDF "g$n" "$n" 1e-5 1e5 6e5 1e5 2 volume_%d.p 1e-6 "$growth_repeats" "$work/g${n}_py")" solve_ms)
    fi
    if [[ " ${peers[*]} " == *" octave/ode15s "* ]]; then
      oct_ms=$(field "$(peer_run octave/ode15s "g$n" "$n" 1e-5 1e5 6e5 1e5 2 volume_%d.p 1e-6 "$growth_repeats" "$work/g${n}_oct")" solve_ms)
    fi
    echo "$n $eqs $lib_ready $lib_sim $lib_steps $lib_dae $lib_rss $flat_ready $flat_sim $flat_steps $flat_rss $hw_sim $hw_steps $hw_rss $scipy_ms $oct_ms $lib_cpu $flat_cpu $two_ready $two_sim $two_steps $two_cpu $two_rss $two_dae" >>"$growth_file"
  done
  interval=1e-3 rss_timer=()

  pneumo_growth_table "pneumo, library model (gen_chain.sh)" 3 4 5 6 7 17 2 0
  pneumo_growth_table "pneumo, two-port volumes (gen_chain.sh --two-port)" 19 20 21 24 23 22 0 12
  prev=()
  while read -r n _ _ _ _ _ _ fr fs fst frss hs hst hrss py oc _ fc _; do
    bench_row "the same equations: pneumo on the flat model, hand-written C++, SciPy BDF, Octave ode15s" \
      "n=$n" "flat_ready_ms=$fr" "ready_exp=$(exponent "${prev[0]:-}" "${prev[1]:-}" "$n" "$fr")" "flat_sim_ms=$fs" \
      "sim_exp=$(exponent "${prev[0]:-}" "${prev[2]:-}" "$n" "$fs")" "steps=$fst" "cpu_ms=$fc" \
      "cpu_exp=$(exponent "${prev[0]:-}" "${prev[3]:-}" "$n" "$fc")" "peak_MB=$(mb "$frss")" \
      "hw_sim_ms=$hs" "hw_steps=$hst" "hw_peak_MB=$(mb "$hrss")" "flat/hw=$(ratio "$fs" "$hs")" \
      "scipy_BDF_ms=$py" "octave_ode15s_ms=$oc"
    prev=("$n" "$fr" "$fs" "$fc")
  done <"$growth_file"
  read -r n _ _ _ _ _ _ _ fs _ _ hs _ <<<"$(tail -1 "$growth_file")"
  bench_ratio "flat chain of $n: pneumo / hand-written simulate" "$(ratio "$fs" "$hs")" "hand-written C++"
  bench_note "Chain of n volumes, 0..2 s, rtol 1e-6, atol 1e-8 x nominal, output every 1e-2 s (all n pressures); medians of $growth_repeats runs. ready_ms: parse_to_ready; exp: local exponent from the previous n (1 = linear); us/step/n: simulate time per IDA step per volume; cpu_ms: user + system CPU time of the whole pneumo process (parse, compile, simulate), steadier than wall time on a loaded machine; sim/hw: against the hand-written C++ of the flat equations."
fi
case $status in
  0) bench_finish ;;
  3) bench_finish disagree ;;
  *) bench_finish failed ;;
esac
exit $status
