within Pneumo.Control;
block PID "PID with a filtered derivative, back-calculation anti-windup and output limits"
  extends Pneumo.Control.PartialController;
  extends Pneumo.Control.PIDParameters(Tf(min = 1e-9));
  parameter Pneumo.Types.Time Tt(min = 1e-9) = 0.1 "Anti-windup tracking time constant";
  Real I(start = 0, fixed = true) "Integral of the error (rad.s)";
  Real xf(start = 0, fixed = true) "Derivative filter state (rad)";
  Real D(unit = "rad/s") "Filtered error derivative";
  Real v(unit = "N.m") "Output before the limits";
equation
  // Filtered derivative of the error: D = s/(Tf s + 1) e
  der(xf) = (e - xf)/Tf;
  D = (e - xf)/Tf;
  v = kp*e + ki*I + kd*D;
  // The limited output; the integral is pulled back while the output saturates
  u = noEvent(min(max(v, -u_max), u_max));
  der(I) = e + (u - v)/(ki*Tt + 1e-12);
end PID;
