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
  extends Pneumo.Control.EPSMCParameters;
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
