within Pneumo.Control;
block SampledPSMC "Proxy-based sliding mode control (Kikuuwe et al. 2010), discrete-time form"
  /* Kikuuwe, Yasukouchi, Fujimoto, Yamamoto, "Proxy-based sliding mode control:
     a safer extension of PID position control", IEEE T-RO 26(4):670-683, 2010,
     backward-Euler form (its eqs. 31-36), written with a_k the integral of (p - q):
       sigma_k = (qd_k - q_k) + (H/T) [(qd_k - qd_k-1) - (q_k - q_k-1)]
       tau*_k  = (B + K T + L T^2)/(H + T) sigma_k
                 + (K H + L T H - B)/(H + T) (a_k-1 - a_k-2)/T + L a_k-1
       tau_k   = sat_F(tau*_k)
       a_k     = [(B + K T) a_k-1 + B (a_k-1 - a_k-2) + T^2 tau_k] / (B + K T + L T^2)
       p_k     = q_k + (a_k - a_k-1)/T
     With H = 0 and F -> infinity it is exactly the discrete PID
       tau_k = K e_k + B (e_k - e_k-1)/T + L T sum(e) (backward Euler). */
  extends Pneumo.Control.PartialSampled(u_max = 1e3);
  extends Pneumo.Control.PSMCParameters;
  discrete Real sigma(start = 0) "Sliding variable (rad)";
  discrete Real tau_star(start = 0) "Unlimited torque (N.m)";
  discrete Real a(start = 0) "Integral of p - q (rad.s)";
  discrete Real a1(start = 0) "a at the previous sample";
  discrete Real qd1(start = 0) "Reference at the previous sample (rad)";
  discrete Real q1(start = 0) "Measurement at the previous sample (rad)";
  discrete Real p(start = 0) "Proxy position (rad)";
  Boolean first(start = true) "True until the first sample has run";
equation
  when sample(t0, Ts) then
    // The previous sample's values (at the first sample: the current ones)
    qd1 = r;
    q1 = y;
    sigma = (r - y) + H/Ts*(if pre(first) then 0 else (r - pre(qd1)) - (y - pre(q1)));
    tau_star = (B + K*Ts + L*Ts^2)/(H + Ts)*sigma + (K*H + L*Ts*H - B)/(H + Ts)*(pre(a) - pre(a1))/Ts + L*pre(a);
    u_held = min(max(tau_star, -u_max), u_max);
    a = ((B + K*Ts)*pre(a) + B*(pre(a) - pre(a1)) + Ts^2*u_held)/(B + K*Ts + L*Ts^2);
    a1 = pre(a);
    p = y + (a - pre(a))/Ts;
    first = false;
  end when;
end SampledPSMC;
