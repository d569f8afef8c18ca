within Pneumo.Control;
block SampledEPSMC "Extended proxy-based sliding mode control, sampled (semi-implicit Euler on the proxy)"
  /* The continuous law of EPSMC, with the proxy integrated once per sample:
       sigma_k = (dr - w_p_k-1) + H (r - p_k-1) + I Ip_k-1
       w_p_k = w_p_k-1 + Ts/m_p [Gamma sat(sigma_k/phi) - Kp (p_k-1 - y) + m_p ddr
                                + m_p H (dr - w_p_k-1) + m_p I (r - p_k-1)]
       p_k = p_k-1 + Ts w_p_k,  Ip_k = Ip_k-1 + Ts (r - p_k)
       u_k = J [Kp (p_k - y) + ddr + H (dr - dy) + I (r - y)] - tau_model, held until the next sample. */
  extends Pneumo.Control.PartialSampled;
  extends Pneumo.Control.EPSMCParameters;
  discrete Real p(start = p_start) "Proxy angle (rad)";
  discrete Real w_p(start = 0) "Proxy angular velocity (rad/s)";
  discrete Real Ip(start = 0) "Integral of r - p (rad.s)";
  discrete Real sigma_p(start = 0) "Proxy sliding variable (rad/s)";
equation
  when sample(t0, Ts) then
    sigma_p = (dr - pre(w_p)) + H*(r - pre(p)) + I*pre(Ip);
    w_p = pre(w_p) + Ts/m_p*(Gamma*min(max(sigma_p/phi, -1), 1) - Kp*(pre(p) - y) + m_p*ddr + m_p*H*(dr - pre(w_p)) + m_p*I*(r - pre(p)));
    p = pre(p) + Ts*w_p;
    Ip = pre(Ip) + Ts*(r - p);
    u_held = min(max(J*(Kp*(p - y) + ddr + H*(dr - dy) + I*(r - y)) - tau_model, -u_max), u_max);
  end when;
end SampledEPSMC;
