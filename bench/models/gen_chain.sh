#!/usr/bin/env bash
# Prints the Modelica model VolumeChain<N>: supply -> orifice_1 -> volume_1 -> orifice_2 -> ...
# -> volume_N -> orifice_<N+1> -> exhaust, as explicit instances and connect() equations.
#
# usage: gen_chain.sh N [--C v] [--b v] [--m v] [--pr-lam v] [--V v] [--p-start v]
#                       [--p-supply v] [--p-exhaust v] [--stop v] [--interval v] [--rtol v]
#                       [--stream-temperature true|false] [--two-port]
# The defaults match bench_chain_handwritten; bench/cases/engine-core passes every value explicitly.
# --stream-temperature false gives the orifices useStreamTemperature = false (upstream
# temperature the constant T = T0 instead of the mixed stream enthalpy); the default, true,
# keeps the library default.
# --two-port builds the chain of Chambers.Volume with nPorts = 2 (orifice_i -> ports[1], ports[2] ->
# orifice_i+1), as a Modelica.Fluid user gives a volume one port per connection; the default
# joins each Chambers.Volume and its two orifices in one three-member connection.
set -euo pipefail

usage() {
  awk 'NR >= 5 && NR <= 7 { sub(/^# ?/, ""); print }' "$0" >&2
  exit 2
}

[[ $# -ge 1 ]] || usage
n=$1
shift
if [[ ! $n =~ ^[1-9][0-9]*$ ]]; then
  echo "gen_chain.sh: N must be a positive integer, got '$n'" >&2
  exit 2
fi

C=4e-9 b=0.3 m=0.5 pr_lam=0.999 V=1e-5 p_start=1e5 p_supply=6e5 p_exhaust=1e5
stop=2 interval=1e-3 rtol=1e-6 stream_temperature=true two_port=0
number='^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$'
while [[ $# -gt 0 ]]; do
  if [[ $1 == --two-port ]]; then
    two_port=1
    shift
    continue
  fi
  [[ $# -ge 2 ]] || usage
  if [[ $1 == --stream-temperature ]]; then
    [[ $2 == true || $2 == false ]] ||
      { echo "gen_chain.sh: --stream-temperature must be true or false, got '$2'" >&2; exit 2; }
    stream_temperature=$2
    shift 2
    continue
  fi
  [[ $2 =~ $number ]] || { echo "gen_chain.sh: '$2' for $1 is not a number" >&2; exit 2; }
  case $1 in
    --C) C=$2 ;;
    --b) b=$2 ;;
    --m) m=$2 ;;
    --pr-lam) pr_lam=$2 ;;
    --V) V=$2 ;;
    --p-start) p_start=$2 ;;
    --p-supply) p_supply=$2 ;;
    --p-exhaust) p_exhaust=$2 ;;
    --stop) stop=$2 ;;
    --interval) interval=$2 ;;
    --rtol) rtol=$2 ;;
    *) usage ;;
  esac
  shift 2
done

# Declarations, in flow order.
orifice="C = $C, b = $b, subsonicIndex = $m, pr_lam = $pr_lam"
[[ $stream_temperature == false ]] && orifice+=", useStreamTemperature = false"
volume="V = $V, p_start = $p_start" port_in="ports[1]" port_out="ports[1]"
[[ $two_port -eq 1 ]] && volume+=", nPorts = 2" port_out="ports[2]"
echo "model VolumeChain$n \"Chain of $n volumes joined by ISO 6358 orifices (generated)\""
echo "  Pneumo.Sources.FixedPressure supply(p = $p_supply);"
for ((i = 1; i <= n; i++)); do
  echo "  Pneumo.Restrictions.OrificeISO6358 orifice_$i($orifice);"
  echo "  Pneumo.Chambers.Volume volume_$i($volume);"
done
echo "  Pneumo.Restrictions.OrificeISO6358 orifice_$((n + 1))($orifice);"
echo "  Pneumo.Sources.FixedPressure exhaust(p = $p_exhaust);"

# Connections: every volume meets the orifice before and the orifice after it (at one port,
# or with --two-port at ports[1] and ports[2]).
echo "equation"
echo "  connect(supply.port, orifice_1.port_a);"
for ((i = 1; i <= n; i++)); do
  echo "  connect(orifice_$i.port_b, volume_$i.$port_in);"
  echo "  connect(volume_$i.$port_out, orifice_$((i + 1)).port_a);"
done
echo "  connect(orifice_$((n + 1)).port_b, exhaust.port);"
echo "  annotation(experiment(StartTime = 0, StopTime = $stop, Interval = $interval,"
echo "    Tolerance = $rtol));"
echo "end VolumeChain$n;"
