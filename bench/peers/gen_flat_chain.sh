#!/usr/bin/env bash
# Prints the volume chain (or the charged tank) as one flat model with the peers' equations
# written directly in pneumo's language: no library components, only the pressures p_i as
# states and the ISO 6358 flows w_k, exactly as chain_scipy.py and chain_octave.m have them.
# It separates the engine's own cost from what the library's stream-energy connectors add.
#
# usage: gen_flat_chain.sh N V P0 P_UP P_DOWN STOP [NAMES]
#   P_DOWN = nan: no orifice after the last volume (the tank). NAMES: "volume" (default,
#   variables volume_<i>.p... written as volume_<i>_p) or "tank" (a single tank_p).
set -euo pipefail
[[ $# -ge 6 ]] || { awk 'NR >= 6 && NR <= 8 { sub(/^# ?/, ""); print }' "$0" >&2; exit 2; }
n=$1 V=$2 p0=$3 p_up=$4 p_down=$5 stop=$6 names=${7:-volume}
C=4e-9 b=0.3 m=0.5 pr_lam=0.999

awk -v n="$n" -v V="$V" -v p0="$p0" -v pup="$p_up" -v pdown="$p_down" -v stop="$stop" \
  -v C="$C" -v b="$b" -v m="$m" -v prl="$pr_lam" -v names="$names" '
  function p(i) {
    if (i == 0) return "p_up"
    if (i == n + 1) return "p_down"
    return names == "tank" ? "tank_p" : "volume_" i "_p"
  }
  BEGIN {
    has_down = pdown != "nan"
    last = has_down ? n + 1 : n
    print "model FlatChain" n " \"" n " isothermal volumes and ISO 6358 orifices, flat equations (generated)\""
    print "  parameter Real R = 287.05;"
    print "  parameter Real T0 = 293.15;"
    print "  parameter Real V = " V ";"
    print "  parameter Real g = " C " * 1.185 \"C rho0\";"
    print "  parameter Real b = " b ";"
    print "  parameter Real m = " m ";"
    print "  parameter Real pr_lam = " prl ";"
    print "  parameter Real phi_lam = (1 - ((pr_lam - b)/(1 - b))^2)^m;"
    print "  parameter Real p_up = " pup ";"
    if (has_down) print "  parameter Real p_down = " pdown ";"
    for (i = 1; i <= n; i++)
      print "  Real " p(i) "(start = " p0 ", fixed = true, nominal = 1e5);"
    for (k = 1; k <= last; k++)
      print "  Real w_" k "(nominal = 1e-3); Real pu_" k "; Real pd_" k "; Real pr_" k "; Real phi_" k ";"
    print "equation"
    for (k = 1; k <= last; k++) {
      a = p(k - 1); c = p(k)
      print "  pu_" k " = noEvent(max(" a ", " c "));"
      print "  pd_" k " = noEvent(min(" a ", " c "));"
      print "  pr_" k " = pd_" k "/pu_" k ";"
      print "  phi_" k " = noEvent(if pr_" k " <= b then 1 elseif pr_" k " <= pr_lam then (1 - ((pr_" k " - b)/(1 - b))^2)^m else phi_lam*(1 - pr_" k ")/(1 - pr_lam));"
      print "  w_" k " = noEvent(if " a " >= " c " then g*pu_" k "*phi_" k " else -g*pu_" k "*phi_" k ");"
    }
    for (i = 1; i <= n; i++) {
      out = (i < n || has_down) ? " - w_" (i + 1) : ""
      print "  der(" p(i) ") = R*T0/V*(w_" i out ");"
    }
    print "  annotation(experiment(StartTime = 0, StopTime = " stop ", Tolerance = 1e-6));"
    print "end FlatChain" n ";"
  }'
