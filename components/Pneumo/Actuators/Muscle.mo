within Pneumo.Actuators;
model Muscle "Pneumatic artificial muscle (McKibben type, default FESTO DMSP-20-200N): a gas chamber whose volume follows the contraction, with a replaceable force law, a stroke end stop and a tension that is never negative"
  extends Pneumo.Chambers.PartialChamber(A_wall = 2*Pneumo.Constants.pi*data.r0*L0);
  extends Pneumo.Mechanics.Translational.PartialCompliant;
  parameter Pneumo.Actuators.Data.DMSP20_200N data "Geometry and Tondu-Lopez fit of the muscle";
  replaceable model ForceLaw = Pneumo.Actuators.ForceLaws.TonduLopez constrainedby Pneumo.Actuators.ForceLaws.PartialForceLaw
    "Force law (Actuators.ForceLaws: TonduLopez, ThreeElement, Table, ThreeElementSeedSet32)";
  parameter Pneumo.Types.AbsolutePressure p_ambient = 101325 "Ambient pressure, the reference of the gauge pressure (ISO 2533 sea level)";
  parameter Real pretension(unit = "1") = 0
    "Pre-stretch of the mounted muscle: its length is L0*(1 + pretension) when s_rel = 0 (FESTO: up to 5 %)";
  final parameter Real a_TL(unit = "1") = forceLaw.a_TL "Tondu-Lopez a = 3/tan(alpha0)^2 (from the force law's geometry)";
  final parameter Real b_TL(unit = "1") = forceLaw.b_TL "Tondu-Lopez b = 1/sin(alpha0)^2 (from the force law's geometry)";
  parameter Pneumo.Types.Length L0 = data.L0 "Nominal length, relaxed and unpressurised";
  parameter Pneumo.Types.Length L_mount = L0*(1 + pretension) "Muscle length at s_rel = flange_b.s - flange_a.s = 0";
  parameter Boolean useEndStop = true "= true: stiff end stops keep the contraction within the stroke eps_max and above the braid lock eps_lock";
  parameter Pneumo.Types.TranslationalSpringConstant k_stop = 1e6 "End stop stiffness (1 mm per kN; an engineering choice)";
  parameter Pneumo.Types.TranslationalDampingConstant d_stop = 1e3 "End stop damping (an engineering choice: about critical for a few kg behind the stop)";
  final parameter Pneumo.Types.Volume V0 = Pneumo.Constants.pi*data.r0^2*L0 "Volume of the relaxed muscle, pi r0^2 L0";
  final parameter Real eps_lock(unit = "1") = 1 - 1/cos(data.alpha0)
    "Contraction at which a stretched braid locks (fibres parallel to the axis, zero volume in the Chou-Hannaford law): -10.6 % for the DMSP-20 fit";
  Pneumo.Types.Length L "Muscle length";
  Real eps(unit = "1") "Contraction (L0 - L)/L0: 0 relaxed, eps_max at the end of the stroke, negative when stretched";
  Real eps_dot(unit = "1/s") "Contraction rate";
  Pneumo.Types.Length x "Contraction as a length, eps*L0";
  Pneumo.Types.Velocity x_dot "Contraction velocity (positive while contracting)";
  Pneumo.Types.Pressure p_gauge "Gauge pressure, never below 0 in the force laws";
  ForceLaw forceLaw(data = data) "Force of the muscle from its pressure and contraction";
  Pneumo.Types.Force F_model "Force of the force law before clamping";
  Pneumo.Types.Force tension "Tension of the muscle: F_model clamped at zero (a muscle cannot push)";
  Pneumo.Types.Force f_stop "Force of the end stops: pushing the flanges apart beyond the stroke, pulling them together beyond the braid lock";
  Real K(unit = "N/m") "Spring coefficient of the force law (0 for a static law)";
  Real B(unit = "N.s/m") "Damping coefficient of the force law (0 for a static law)";
equation
  // Kinematics: contraction from the flange positions
  L = L_mount + s_rel;
  eps = (L0 - L)/L0;
  eps_dot = -v_rel/L0;
  x = eps*L0;
  x_dot = eps_dot*L0;
  // Chamber volume, Chou-Hannaford geometry with an inextensible braid: V = V0 (1 - eps) (1 - cos(alpha0)^2 (1 - eps)^2)/sin(alpha0)^2
  // The law is valid down to the braid lock eps_lock; beyond it the geometric volume would turn negative, so it stays at zero there
  V_gas = data.V_dead + noEvent(if eps > eps_lock then V0*(1 - eps)*(1 - cos(data.alpha0)^2*(1 - eps)^2)/sin(data.alpha0)^2 else 0);
  dVdt = noEvent(if eps > eps_lock then V0*(3*cos(data.alpha0)^2*(1 - eps)^2 - 1)/sin(data.alpha0)^2*eps_dot else 0);
  p_gauge = noEvent(max(p - p_ambient, 0));
  // The force law
  forceLaw.p_gauge = p_gauge;
  forceLaw.eps = eps;
  forceLaw.x = x;
  forceLaw.x_dot = x_dot;
  F_model = forceLaw.F;
  K = forceLaw.K;
  B = forceLaw.B;
  // A muscle pulls only
  tension = noEvent(max(F_model, 0));
  // End stops: at the end of the stroke a stiff spring-damper that only pushes; at the braid lock
  // (stretched) one that only pulls, as the locked braid does
  f_stop = if useEndStop and eps > data.eps_max then noEvent(max(0, k_stop*L0*(eps - data.eps_max) + d_stop*x_dot))
    elseif useEndStop and eps < eps_lock then noEvent(min(0, k_stop*L0*(eps - eps_lock) + d_stop*x_dot)) else 0;
  // Force pulling the flanges together
  f = tension - f_stop;
  // Checks: the pre-stretch within the datasheet's limit, and the stroke when there is no end stop
  assert(pretension <= data.pretension_max, "Muscle: pretension exceeds data.pretension_max (FESTO: at most 5 %); mount the muscle less stretched");
  assert(useEndStop or eps <= data.eps_max, "Muscle: contracted beyond its stroke data.eps_max with useEndStop = false; set useEndStop = true or limit the travel");
end Muscle;
