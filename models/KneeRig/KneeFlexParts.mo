/* The smooth parts of KneeFlexPlant, the knee rig written for direct collocation (pneumo optimize):
   each is the library component of the same role with its events and kinks removed, as its
   comment says. A package, so that its parts are not taken for models on their own. */
package KneeFlexParts "Smooth, event-free valve, restriction, muscle and cable of the knee-flexion plant"
  /* An ISO 6358-1 restriction written smooth for direct collocation, isothermal (the knee-flexion
     plant's gas stays at the reference temperature: the upstream temperature is T0 and the gas
     leaves both ports with the enthalpy cp T0, so no stream mixing is needed).

     With p_up, p_dn the higher and lower port pressures, pr = p_dn/p_up, s = dp/p_up and
     w = (pr - b)/(1 - b), ISO 6358-1 (m = 1/2) gives
       m_flow = opening C rho0 p_up sign(dp) sqrt(1 - w^2)  (1 when choked, w <= 0).
     Since 1 - w = |s|/(1 - b), sqrt(1 - w^2) = sqrt(|s|) sqrt(1 + w)/sqrt(1 - b): the only
     singular factor is sqrt(|s|), and it is replaced by the regularised root
     s/(s^2 + delta^2)^(1/4), linear for |s| << delta and low by the fraction delta^2/(4 s^2)
     beyond (2.5e-5 at |s| = 100 delta = 0.1). The subsonic branch is divided by that root at
     s = 1 - b, so it meets the choked branch with equal value and slope at pr = b (C1). The flow is C1 everywhere, odd in
     dp and has a finite slope at dp = 0: no events, no infinite derivative. */
  model Orifice "Smooth ISO 6358-1 restriction (m = 0.5, isothermal) scaled by an opening: C1, no events"
    Pneumo.Interfaces.GasPort port_a "Gas port a (positive m_flow enters here)";
    Pneumo.Interfaces.GasPort port_b "Gas port b (positive m_flow leaves here)";
    Pneumo.Types.MassFlowRate m_flow "Mass flow rate from port_a to port_b";
    Pneumo.Types.Pressure dp "Pressure difference port_a.p - port_b.p";
    parameter Pneumo.Types.SonicConductance C = 4e-9 "Sonic conductance at full opening";
    parameter Pneumo.Types.PressureRatio b = 0.3 "Critical pressure ratio";
    parameter Real delta(unit = "1") = 1e-3
      "Relative pressure drop below which the flow is linearised (the library's pr_lam = 0.999)";
    final parameter Real root_b(unit = "1") = (1 - b)/((1 - b)^2 + delta^2)^0.25 "Regularised root at the critical ratio";
    input Real opening(unit = "1") "Factor on C, the metered opening of a valve path (positive)";
    Pneumo.Types.AbsolutePressure p_up(start = 1e5) "Upstream (higher) absolute pressure";
    Real s(unit = "1") "Relative pressure drop dp/p_up, signed";
    Real w(unit = "1") "Normalised subsonic coordinate (pr - b)/(1 - b), pr = 1 - |s|";
    Real phi(unit = "1") "Signed flow function: +-1 when choked";
  equation
    // No storage: what enters at port_a leaves at port_b
    port_a.m_flow = m_flow;
    port_b.m_flow = -m_flow;
    dp = port_a.p - port_b.p;
    // Isothermal: gas leaves either port at the reference temperature (no inStream() mixing, whose
    // ratios of near-zero flows would be unknowns of the collocation problem)
    port_a.h_outflow = Pneumo.Media.Air.cp*Pneumo.Media.Air.T0;
    port_b.h_outflow = Pneumo.Media.Air.cp*Pneumo.Media.Air.T0;
    // The higher pressure is upstream (max is C1 in the product p_up*phi, which vanishes there)
    p_up = noEvent(max(port_a.p, port_b.p));
    s = dp/p_up;
    w = (1 - noEvent(abs(s)) - b)/(1 - b);
    // Choked, or subsonic with the regularised root (C1 at pr = b, see above)
    phi = noEvent(if w <= 0 then (if s > 0 then 1 else -1) else s/(s^2 + delta^2)^0.25*sqrt(1 + w)/root_b);
    m_flow = opening*C*Pneumo.Media.Air.rho0*p_up*phi;
  end Orifice;

  /* The MPYE-5 valve on one muscle (as Pneumo.Valves.ProportionalValve53As33, same parameters), written
     smooth for direct collocation:
     - the spool follows the command statically, x = (u - u_closed)/u_span: its 125 Hz natural
       frequency (a 1.3 ms time constant) is far above the 1 s motions designed with this plant;
     - the dead band is a smooth ramp, ramp(y) = (y + sqrt(y^2 + e^2))/2 of y = (x - overlap)/(1 - overlap),
       with e = 0.005: at most e/2 = 2.5e-3 above the library's clipped ramp (at its corner), 3e-4 for
       |y| >= 0.02, and 3e-4 at the closed centre (next to the 2e-3 leakage);
     - no clamp at full opening: the commands are bounded to 0-10 V (|x| <= 1) in the problems;
     - the paths are KneeFlexParts.Orifice (smooth ISO 6358-1, isothermal). */
  model Valve "Proportional 3-way valve for one muscle, smooth: static spool, smooth dead band, smooth ISO 6358 paths"
    Pneumo.Interfaces.RealInput u(unit = "V") "Command voltage: 5 V closed, 10 V full P->A, 0 V full A->R";
    Pneumo.Interfaces.GasPort port_P "Supply";
    Pneumo.Interfaces.GasPort port_A "Work port (the muscle)";
    Pneumo.Interfaces.GasPort port_R "Exhaust";
    parameter Real u_closed(unit = "V") = 5 "Command of the closed centre position";
    parameter Real u_span(unit = "V") = 5 "Command change from the centre to full opening";
    parameter Pneumo.Types.VolumeFlowRate Qn = 100/60000 "Nominal flow of one path, ANR at 7 to 6 bar absolute (MPYE-5-M5-010-B)";
    parameter Pneumo.Types.PressureRatio b = 0.3 "Critical pressure ratio of a path (as the library valve)";
    parameter Pneumo.Types.SonicConductance C = Qn/(7e5*(1 - ((6/7 - b)/(1 - b))^2)^0.5) "Sonic conductance of a fully open path, from Qn";
    parameter Real overlap(unit = "1") = 0.02 "Overlap (dead band) on each side of the centre, fraction of the stroke";
    parameter Real leakage(unit = "1") = 0.002 "Conductance of a closed path as a fraction of C";
    parameter Real e_ramp(unit = "1") = 0.005 "Rounding of the dead-band corner";
    Real x(unit = "1") "Spool position, -1 to 1";
    Real a_plus(unit = "1") "Opening of P->A, relative to full";
    Real a_minus(unit = "1") "Opening of A->R, relative to full";
    KneeFlexParts.Orifice pathPA(C = C, b = b) "Supply to the muscle";
    KneeFlexParts.Orifice pathAR(C = C, b = b) "Muscle to exhaust";
  equation
    // Static spool
    x = (u - u_closed)/u_span;
    // Smooth dead band plus leakage
    a_plus = leakage + (1 - leakage)*((x - overlap)/(1 - overlap) + sqrt(((x - overlap)/(1 - overlap))^2 + e_ramp^2))/2;
    a_minus = leakage + (1 - leakage)*((-x - overlap)/(1 - overlap) + sqrt(((-x - overlap)/(1 - overlap))^2 + e_ramp^2))/2;
    pathPA.opening = a_plus;
    pathAR.opening = a_minus;
    connect(port_P, pathPA.port_a);
    connect(pathPA.port_b, port_A);
    connect(port_A, pathAR.port_a);
    connect(pathAR.port_b, port_R);
  end Valve;

  /* The DMSP-20-200N muscle of Pneumo.Actuators.Muscle (Tondu-Lopez force, Chou-Hannaford volume,
     isothermal chamber: the same equations and data), written smooth for direct collocation:
     - the gauge pressure in the force law is a smooth max(p - p_ambient, 0),
       (dp + sqrt(dp^2 + dp_smooth^2))/2 with dp_smooth = 1 kPa: 500 Pa at ambient, within 1 Pa of
       p - p_ambient above 0.25 bar gauge;
     - no end stop (it is an event): the problems bound the contraction by eps_max as a constraint,
       and the Tondu-Lopez force of this fit vanishes at 25 % contraction, so within the stroke
       the tension is positive and needs no clamp. */
  model Muscle "DMSP-20-200N muscle, Tondu-Lopez force, isothermal, smooth gauge pressure, no end stop"
    extends Pneumo.Chambers.PartialChamber(A_wall = 2*Pneumo.Constants.pi*data.r0*L0);
    extends Pneumo.Mechanics.Translational.PartialCompliant;
    parameter Pneumo.Actuators.Data.DMSP20_200N data "Geometry and Tondu-Lopez fit of the muscle";
    parameter Pneumo.Types.AbsolutePressure p_ambient = 101325 "Ambient pressure, the reference of the gauge pressure";
    parameter Pneumo.Types.Pressure dp_smooth = 1000 "Rounding of the gauge pressure at ambient";
    parameter Real pretension(unit = "1") = 0 "Pre-stretch of the mounted muscle: length L0*(1 + pretension) at s_rel = 0";
    parameter Pneumo.Types.Length L0 = data.L0 "Nominal length, relaxed and unpressurised";
    parameter Pneumo.Types.Length L_mount = L0*(1 + pretension) "Muscle length at s_rel = 0";
    final parameter Real a_TL(unit = "1") = 3/tan(data.alpha0)^2 "Tondu-Lopez a = 3/tan(alpha0)^2";
    final parameter Real b_TL(unit = "1") = 1/sin(data.alpha0)^2 "Tondu-Lopez b = 1/sin(alpha0)^2";
    final parameter Pneumo.Types.Volume V0 = Pneumo.Constants.pi*data.r0^2*L0 "Volume of the relaxed muscle";
    Pneumo.Types.Length L "Muscle length";
    Real eps(unit = "1") "Contraction (L0 - L)/L0";
    Real eps_dot(unit = "1/s") "Contraction rate";
    Pneumo.Types.Pressure p_gauge "Smoothed gauge pressure used in the force law";
    Pneumo.Types.Force tension "Tondu-Lopez tension";
  equation
    // Kinematics: contraction from the flange positions
    L = L_mount + s_rel;
    eps = (L0 - L)/L0;
    eps_dot = -v_rel/L0;
    // Chamber volume, Chou-Hannaford geometry with an inextensible braid
    V_gas = data.V_dead + V0*(1 - eps)*(1 - cos(data.alpha0)^2*(1 - eps)^2)/sin(data.alpha0)^2;
    dVdt = V0*(3*cos(data.alpha0)^2*(1 - eps)^2 - 1)/sin(data.alpha0)^2*eps_dot;
    // Smooth gauge pressure and the Tondu-Lopez static force
    p_gauge = (p - p_ambient + sqrt((p - p_ambient)^2 + dp_smooth^2))/2;
    tension = Pneumo.Constants.pi*data.r0^2*p_gauge*(a_TL*(1 - data.k_TL*eps)^2 - b_TL);
    f = tension;
  end Muscle;

  /* The cable of Pneumo.Mechanics.CablePulley held taut and inextensible, for direct collocation:
     the free end follows the pulley, s = s_taut - sense r phi, so no relation switches between taut
     and slack. Valid while the muscle pulls (its tension is never negative); the library cable's
     elasticity (2e6 N/m: 0.2 mm, 0.4 deg of knee angle at 400 N) is neglected. */
  model Cable "Taut inextensible cable on a pulley: translational flange to rotational flange, no events"
    parameter Pneumo.Types.Length r = 0.03 "Pulley radius";
    parameter Integer sense = 1 "+1 when the tension turns the pulley towards +phi (flexor), -1 towards -phi (extensor)";
    parameter Pneumo.Types.Position s_taut = 0 "Position of flange_a while flange_b.phi = 0";
    Pneumo.Interfaces.Flange_a flange_a "Free end of the cable (the muscle side)";
    Pneumo.Interfaces.RotFlange_b flange_b "Pulley, fixed to the joint";
    Pneumo.Types.Force tension "Cable tension";
  equation
    // Geometry: turning the pulley in its pulling sense draws the free end towards it
    flange_a.s = s_taut - sense*r*flange_b.phi;
    // The tension pulls the free end towards the pulley and turns the pulley in its pulling sense
    flange_a.f = -tension;
    flange_b.tau = -sense*r*tension;
    assert(sense == 1 or sense == -1, "KneeFlexParts.Cable: sense must be +1 or -1");
  end Cable;

end KneeFlexParts;
