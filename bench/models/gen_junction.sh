#!/usr/bin/env bash
# Prints the model JunctionN: N supplies at different pressures and temperatures feed one
# junction through N ISO 6358 orifices (Pneumo library, -L components); the junction drains
# through one orifice to the atmosphere. The junction's stream mixing couples every orifice's
# upstream temperature to every flow (an N-member stream connection set).
#
# usage: gen_junction.sh N
set -euo pipefail
n=${1:-}
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "usage: gen_junction.sh N (a positive integer)" >&2; exit 2; }
cat <<MO
model JunctionN "N orifices from N supplies into one junction, one outlet"
  parameter Integer N = $n;
  Pneumo.Sources.FixedPressure supply[N](p = {3e5 + 3e5*i/N for i in 1:N},
    T = {280 + 40*i/N for i in 1:N});
  Pneumo.Restrictions.OrificeISO6358 orifice[N];
  Pneumo.Restrictions.OrificeISO6358 outlet(C = N*4e-9);
  Pneumo.Sources.FixedPressure atmosphere(p = 1e5);
equation
  for i in 1:N loop
    connect(supply[i].port, orifice[i].port_a);
    connect(orifice[i].port_b, outlet.port_a);
  end for;
  connect(outlet.port_b, atmosphere.port);
end JunctionN;
MO
