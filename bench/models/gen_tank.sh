#!/usr/bin/env bash
# Prints the Modelica model Tank of the tank example: volume tank discharging through one
# ISO 6358 orifice into a fixed ambient pressure, with every parameter written explicitly.
#
# usage: gen_tank.sh [--C v] [--b v] [--m v] [--pr-lam v] [--V v] [--p0 v] [--p-ambient v]
#                    [--stop v] [--interval v] [--rtol v]
# The defaults match bench_tank_handwritten; bench/cases/engine-core passes every value explicitly.
set -euo pipefail

usage() {
  awk 'NR >= 5 && NR <= 6 { sub(/^# ?/, ""); print }' "$0" >&2
  exit 2
}

C=4e-9 b=0.3 m=0.5 pr_lam=0.999 V=1e-4 p0=6e5 p_ambient=1e5
stop=1 interval=1e-3 rtol=1e-6
number='^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$'
while [[ $# -gt 0 ]]; do
  [[ $# -ge 2 ]] || usage
  [[ $2 =~ $number ]] || { echo "gen_tank.sh: '$2' for $1 is not a number" >&2; exit 2; }
  case $1 in
    --C) C=$2 ;;
    --b) b=$2 ;;
    --m) m=$2 ;;
    --pr-lam) pr_lam=$2 ;;
    --V) V=$2 ;;
    --p0) p0=$2 ;;
    --p-ambient) p_ambient=$2 ;;
    --stop) stop=$2 ;;
    --interval) interval=$2 ;;
    --rtol) rtol=$2 ;;
    *) usage ;;
  esac
  shift 2
done

cat <<MODEL
model Tank "Tank discharging through an ISO 6358 orifice (generated)"
  Pneumo.Chambers.Volume tank(V = $V, p_start = $p0);
  Pneumo.Restrictions.OrificeISO6358 orifice(C = $C, b = $b, subsonicIndex = $m, pr_lam = $pr_lam);
  Pneumo.Sources.FixedPressure ambient(p = $p_ambient);
equation
  connect(tank.ports[1], orifice.port_a);
  connect(orifice.port_b, ambient.port);
  annotation(experiment(StartTime = 0, StopTime = $stop, Interval = $interval, Tolerance = $rtol));
end Tank;
MODEL
