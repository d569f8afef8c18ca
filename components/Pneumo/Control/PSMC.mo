within Pneumo.Control;
block PSMC "Proxy-based sliding mode control (Kikuuwe et al. 2010), continuous time"
  /* A massless proxy p between the reference and the joint:
       sliding variable  sigma = (r - p) + H (dr - der(p))
       sliding mode      tau_a = F sat(sigma/phi)          (sgn regularised by phi)
       PID coupling      tau_c = K (p - y) + B (der(p) - dy) + L int(p - y)
       massless proxy    tau_a = tau_c,  u = tau_c.
     The force limit F bounds the torque; phi -> 0 recovers the set-valued law. */
  extends Pneumo.Control.PartialController;
  extends Pneumo.Control.PSMCParameters;
  parameter Pneumo.Types.Torque F = 20 "Torque limit of the sliding mode";
  parameter Real phi(unit = "rad", min = 1e-12) = 1e-3 "Boundary layer on sigma";
  parameter Pneumo.Types.Angle p_start = 0 "Initial proxy angle";
  Real p(unit = "rad", start = p_start, fixed = true) "Proxy angle";
  Real a(unit = "rad.s", start = 0, fixed = true) "Integral of p - y";
  Real sigma(unit = "rad") "Sliding variable";
equation
  der(a) = p - y;
  sigma = (r - p) + H*(dr - der(p));
  // Massless proxy: the sliding-mode torque equals the coupling torque
  F*noEvent(min(max(sigma/phi, -1), 1)) = K*(p - y) + B*(der(p) - dy) + L*a;
  u = K*(p - y) + B*(der(p) - dy) + L*a;
end PSMC;
