within Pneumo.Valves;
partial model PartialProportionalValve "Spool of a proportional closed-centre valve: 0-10 V command (5 V closed), second-order spool dynamics, overlap and leakage; the metered openings of its paths"
  replaceable package Medium = Pneumo.Media.Air constrainedby Pneumo.Media.PartialMedium "Gas in the component (redeclare with a Pneumo.Media package)";
  Pneumo.Interfaces.RealInput u(unit = "V") "Command voltage: 5 V closed, 10 V full P->A (and B->R), 0 V full A->R (and P->B)";
  parameter Real u_closed(unit = "V") = 5 "Command of the closed centre position (FESTO MPYE-5-...-B: 5 V)";
  parameter Real u_span(unit = "V") = 5 "Command change from the centre to full opening (0-10 V range)";
  parameter Pneumo.Types.VolumeFlowRate Qn = 100/60000
    "Nominal flow of one path, ANR at 7 bar to 6 bar absolute (100 l/min: FESTO MPYE-5-M5-010-B datasheet value, verify)";
  parameter Pneumo.Types.PressureRatio b = 0.3
    "Critical pressure ratio of a path (the datasheet gives only Qn: an assumed typical value, verify by measurement)";
  parameter Real subsonicIndex(unit = "1", min = 0) = 0.5 "Subsonic index of a path (ISO 6358-1 default)";
  parameter Pneumo.Types.SonicConductance C = Qn/(7e5*(1 - ((6/7 - b)/(1 - b))^2)^subsonicIndex)
    "Sonic conductance of a fully open path, from Qn (= 3.93e-9 m3/(s.Pa) with the defaults)";
  parameter Pneumo.Types.Frequency f_spool = 125
    "Natural frequency of the spool (FESTO MPYE-5-M5-010-B datasheet critical frequency 125 Hz, verify; the phase of a second-order system is -90 deg at its natural frequency)";
  parameter Real zeta(unit = "1", min = 0) = 0.7 "Damping ratio of the spool (not on the datasheet: an assumption, verify)";
  parameter Real overlap(unit = "1", min = 0) = 0.02
    "Overlap (dead band) on each side of the centre, as a fraction of the spool stroke (an assumption: the datasheet gives none, verify)";
  parameter Real leakage(unit = "1", min = 0) = 0.002
    "Conductance of a closed path as a fraction of C (an assumption; gives about 0.2 l/min per path at 6 bar: compare the datasheet's leakage)";
  parameter Boolean steadyStart = true
    "= true: the spool starts at rest at its commanded position; = false: at rest at x_start";
  parameter Real x_start(unit = "1") = 0 "Initial spool position when steadyStart = false (0: centre, closed)";
  Real x_cmd(unit = "1") "Commanded spool position, -1 to 1";
  Real x(unit = "1") "Spool position: 0 centre, +1 full P->A and B->R, -1 full P->B and A->R";
  Real v(unit = "1/s", nominal = 2*Pneumo.Constants.pi*f_spool) "Spool velocity (nominal: a full stroke per 1/(2 pi f_spool), the spool's velocity scale)";
  Real a_plus(unit = "1") "Opening of P->A and B->R, relative to full";
  Real a_minus(unit = "1") "Opening of P->B and A->R, relative to full";
initial equation
  // The spool starts at rest, at its commanded position or at x_start
  if steadyStart then
    x = x_cmd;
  else
    x = x_start;
  end if;
  v = 0;
equation
  // Command, clamped to the stroke
  x_cmd = noEvent(min(1, max(-1, (u - u_closed)/u_span)));
  // Second-order spool dynamics: x'' + 2 zeta w x' + w^2 x = w^2 x_cmd, w = 2 pi f_spool
  der(x) = v;
  der(v) = (2*Pneumo.Constants.pi*f_spool)^2*(x_cmd - x) - 2*zeta*(2*Pneumo.Constants.pi*f_spool)*v;
  // Metered openings: nothing within the overlap, linear up to full, plus leakage
  a_plus = leakage + (1 - leakage)*noEvent(min(1, max(0, (x - overlap)/(1 - overlap))));
  a_minus = leakage + (1 - leakage)*noEvent(min(1, max(0, (-x - overlap)/(1 - overlap))));
end PartialProportionalValve;
