within Pneumo.Control;
block EPSMC "Extended proxy-based sliding mode control (the seed paper's eqs. 26-28)"
  /* Sliding manifolds with integral terms (seed eq. 26):
       sigma_p = (dr - w_p) + H (r - p) + I int(r - p)
     Proxy dynamics (seed eq. 28, second line; sgn replaced by a boundary layer):
       m_p der(w_p) = Gamma sat(sigma_p/phi) - Kp (p - y) + m_p ddr + m_p H (dr - w_p) + m_p I (r - p)
     Torque command (seed eq. 27, f_c with b = 1/J and f = tau_model/J):
       u = J [Kp (p - y) + ddr + H (dr - dy) + I (r - y)] - tau_model
     which makes the joint follow der(dy) = Kp (p - y) + ddr + H (dr - dy) + I (r - y)
     when the model is exact (seed eq. 28, first line). Kp is in 1/s2, H in 1/s,
     I in 1/s2 (docs/physics.md, Control: the seed's brackets are inconsistent, eq. 28 is followed). */
  extends Pneumo.Control.PartialController;
  Pneumo.Interfaces.RealInput tau_model "Model-based torque acting on the joint besides u (gravity, passive muscle forces), N.m";
  parameter Pneumo.Types.Inertia J = 0.1 "Inertia of the joint as the controller knows it";
  parameter Real Kp(unit = "1/s2") = 400 "Proxy coupling stiffness";
  parameter Real H(unit = "1/s") = 20 "Sliding-surface slope";
  parameter Real I(unit = "1/s2") = 50 "Integral gain of the manifolds";
  parameter Real Gamma(unit = "rad/s2") = 50 "Switching gain of the proxy";
  parameter Real m_p(unit = "1") = 1 "Proxy mass (relative)";
  parameter Real phi(unit = "rad/s", min = 1e-12) = 0.01 "Boundary layer on sigma_p";
  parameter Pneumo.Types.Angle p_start = 0 "Initial proxy angle (start it at the initial joint angle)";
  Real p(unit = "rad", start = p_start, fixed = true) "Proxy angle";
  Real w_p(unit = "rad/s", start = 0, fixed = true) "Proxy angular velocity, der(p)";
  Real Ip(unit = "rad.s", start = 0, fixed = true) "Integral of r - p";
  Real sigma_p(unit = "rad/s") "Proxy sliding variable";
equation
  der(p) = w_p;
  der(Ip) = r - p;
  sigma_p = (dr - w_p) + H*(r - p) + I*Ip;
  m_p*der(w_p) = Gamma*noEvent(min(max(sigma_p/phi, -1), 1)) - Kp*(p - y) + m_p*ddr + m_p*H*(dr - w_p) + m_p*I*(r - p);
  u = noEvent(min(max(J*(Kp*(p - y) + ddr + H*(dr - dy) + I*(r - y)) - tau_model, -u_max), u_max));
end EPSMC;
