#!/usr/bin/env bash
# Prints the volume chain supply -> orifice 1 -> volume 1 -> orifice 2 -> ... -> volume N ->
# orifice N+1 -> exhaust, either with arrays of components and a for-equation of connect()
# (--arrays, model ArrayChain<N>) or written out in scalars (the default, model
# ScalarChain<N>). Both declare the orifices first, then the volumes, so the two flat models
# list the same variables and equations in the same order.
#
# usage: gen_array_chain.sh N [--arrays]
set -euo pipefail

[[ $# -ge 1 && $1 =~ ^[1-9][0-9]*$ ]] || { echo "usage: gen_array_chain.sh N [--arrays]" >&2; exit 2; }
n=$1
arrays=0
[[ ${2:-} == --arrays ]] && arrays=1

orifice="C = 4e-9, b = 0.3, subsonicIndex = 0.5, pr_lam = 0.999, useStreamTemperature = false"
volume="V = 1e-5, p_start = 1e5"
if [[ $arrays -eq 1 ]]; then
  each_orifice=$(sed 's/\([A-Za-z_]* =\)/each \1/g' <<<"$orifice")
  each_volume=$(sed 's/\([A-Za-z_]* =\)/each \1/g' <<<"$volume")
  cat <<MO
model ArrayChain$n "Chain of $n volumes joined by ISO 6358 orifices, written with arrays"
  parameter Integer n = $n;
  Pneumo.Sources.FixedPressure supply(p = 6e5);
  Pneumo.Restrictions.OrificeISO6358 orifice[n + 1]($each_orifice);
  Pneumo.Chambers.Volume volume[n]($each_volume);
  Pneumo.Sources.FixedPressure exhaust(p = 1e5);
equation
  connect(supply.port, orifice[1].port_a);
  for i in 1:n loop
    connect(orifice[i].port_b, volume[i].ports[1]);
    connect(volume[i].ports[1], orifice[i + 1].port_a);
  end for;
  connect(orifice[n + 1].port_b, exhaust.port);
  annotation(experiment(StartTime = 0, StopTime = 2, Interval = 1e-3, Tolerance = 1e-6));
end ArrayChain$n;
MO
  exit 0
fi
echo "model ScalarChain$n \"Chain of $n volumes joined by ISO 6358 orifices, written in scalars\""
echo "  Pneumo.Sources.FixedPressure supply(p = 6e5);"
for ((i = 1; i <= n + 1; i++)); do echo "  Pneumo.Restrictions.OrificeISO6358 orifice_$i($orifice);"; done
for ((i = 1; i <= n; i++)); do echo "  Pneumo.Chambers.Volume volume_$i($volume);"; done
echo "  Pneumo.Sources.FixedPressure exhaust(p = 1e5);"
echo "equation"
echo "  connect(supply.port, orifice_1.port_a);"
for ((i = 1; i <= n; i++)); do
  echo "  connect(orifice_$i.port_b, volume_$i.ports[1]);"
  echo "  connect(volume_$i.ports[1], orifice_$((i + 1)).port_a);"
done
echo "  connect(orifice_$((n + 1)).port_b, exhaust.port);"
echo "  annotation(experiment(StartTime = 0, StopTime = 2, Interval = 1e-3, Tolerance = 1e-6));"
echo "end ScalarChain$n;"
