within Pneumo.Actuators;
model Muscle "Pneumatic artificial muscle (McKibben type, default FESTO DMSP-20-200N): a gas chamber whose volume follows the contraction, with selectable force models, a stroke end stop and a tension that is never negative"
  extends Pneumo.Chambers.PartialChamber(A_wall = 2*Pneumo.Constants.pi*data.r0*L0);
  extends Pneumo.Mechanics.Translational.PartialCompliant;
  parameter Pneumo.Actuators.Data.DMSP20_200N data "Geometry and Tondu-Lopez fit of the muscle";
  parameter Pneumo.Types.MuscleForceModel forceModel = Pneumo.Types.MuscleForceModel.TonduLopez "Force model";
  parameter Pneumo.Actuators.Data.ThreeElementSerres2009 threeElement "Coefficients of the three-element model (forceModel = ThreeElement)";
  parameter Pneumo.Actuators.Data.ThreeElementSeedSet32 seedSet32 "Coefficients of the seed paper's set (32) of the three-element model (forceModel = ThreeElementSeedSet32; non-physical)";
  parameter String forceTable = "modelica://Pneumo/Actuators/DMSP20_200N_force.csv"
    "CSV map of the static force in N (forceModel = Table): rows gauge pressure in Pa, columns contraction (the shipped file is computed from the Tondu-Lopez fit: replace it with measured data)";
  parameter Pneumo.Types.AbsolutePressure p_ambient = 101325 "Ambient pressure, the reference of the gauge pressure (ISO 2533 sea level)";
  parameter Real pretension(unit = "1") = 0
    "Pre-stretch of the mounted muscle: its length is L0*(1 + pretension) when s_rel = 0 (FESTO: up to 5 %)";
  parameter Pneumo.Types.Length L0 = data.L0 "Nominal length, relaxed and unpressurised";
  parameter Pneumo.Types.Length L_mount = L0*(1 + pretension) "Muscle length at s_rel = flange_b.s - flange_a.s = 0";
  parameter Boolean useEndStop = true "= true: stiff end stops keep the contraction within the stroke eps_max and above the braid lock eps_lock";
  parameter Pneumo.Types.TranslationalSpringConstant k_stop = 1e6 "End stop stiffness (1 mm per kN; an engineering choice)";
  parameter Pneumo.Types.TranslationalDampingConstant d_stop = 1e3 "End stop damping (an engineering choice: about critical for a few kg behind the stop)";
  final parameter Real a_TL(unit = "1") = 3/tan(data.alpha0)^2 "Tondu-Lopez a = 3/tan(alpha0)^2";
  final parameter Real b_TL(unit = "1") = 1/sin(data.alpha0)^2 "Tondu-Lopez b = 1/sin(alpha0)^2";
  final parameter Pneumo.Types.Volume V0 = Pneumo.Constants.pi*data.r0^2*L0 "Volume of the relaxed muscle, pi r0^2 L0";
  final parameter Real eps_lock(unit = "1") = 1 - 1/cos(data.alpha0)
    "Contraction at which a stretched braid locks (fibres parallel to the axis, zero volume in the Chou-Hannaford law): -10.6 % for the DMSP-20 fit";
  Pneumo.Types.Length L "Muscle length";
  Real eps(unit = "1") "Contraction (L0 - L)/L0: 0 relaxed, eps_max at the end of the stroke, negative when stretched";
  Real eps_dot(unit = "1/s") "Contraction rate";
  Pneumo.Types.Length x "Contraction as a length, eps*L0";
  Pneumo.Types.Velocity x_dot "Contraction velocity (positive while contracting)";
  Pneumo.Types.Pressure p_gauge "Gauge pressure, never below 0 in the force laws";
  Pneumo.Types.Force F_model "Force of the selected model before clamping";
  Pneumo.Types.Force tension "Tension of the muscle: F_model clamped at zero (a muscle cannot push)";
  Pneumo.Types.Force f_stop "Force of the end stops: pushing the flanges apart beyond the stroke, pulling them together beyond the braid lock";
  Real K(unit = "N/m") "Spring coefficient of the three-element and seed models";
  Real B(unit = "N.s/m") "Damping coefficient of the three-element and seed models";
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
  if forceModel == Pneumo.Types.MuscleForceModel.TonduLopez then
    // Tondu-Lopez static model
    K = 0;
    B = 0;
    F_model = Pneumo.Constants.pi*data.r0^2*p_gauge*(a_TL*(1 - data.k_TL*eps)^2 - b_TL);
  elseif forceModel == Pneumo.Types.MuscleForceModel.ThreeElement then
    // Three-element model: contractile element (Tondu-Lopez at eps = 0), spring and damper (Serres 2009), damping blended smoothly by direction
    K = noEvent(if p_gauge <= threeElement.P_K then threeElement.K0_low + threeElement.K1_low*p_gauge else threeElement.K0_high + threeElement.K1_high*p_gauge);
    B = noEvent(if p_gauge <= threeElement.P_B then threeElement.B0_relaxation else threeElement.B2_relaxation + threeElement.B1_relaxation*p_gauge)
      + (threeElement.B_contraction - noEvent(if p_gauge <= threeElement.P_B then threeElement.B0_relaxation else threeElement.B2_relaxation + threeElement.B1_relaxation*p_gauge))*(1 + tanh(x_dot/threeElement.v_blend))/2;
    F_model = Pneumo.Constants.pi*data.r0^2*p_gauge*(a_TL - b_TL) - K*x - B*x_dot;
  elseif forceModel == Pneumo.Types.MuscleForceModel.Table then
    // Static map from a CSV table
    K = 0;
    B = 0;
    F_model = Pneumo.Functions.interpolateCsv2D(forceTable, p_gauge, eps);
  else
    // Three-element model with the seed paper's set (32), P in bar gauge (non-physical)
    K = noEvent(if p_gauge/1e5 <= seedSet32.P_K then seedSet32.K0_low + seedSet32.K1_low*p_gauge/1e5 else seedSet32.K0_high + seedSet32.K1_high*p_gauge/1e5);
    B = seedSet32.B0_deflation + seedSet32.B1_deflation*p_gauge/1e5
      + (seedSet32.B0_inflation + seedSet32.B1_inflation*p_gauge/1e5 - seedSet32.B0_deflation - seedSet32.B1_deflation*p_gauge/1e5)*(1 + tanh(x_dot/seedSet32.v_blend))/2;
    F_model = seedSet32.F0 + seedSet32.F1*p_gauge/1e5 - K*x - B*x_dot;
  end if;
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
