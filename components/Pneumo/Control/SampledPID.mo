within Pneumo.Control;
block SampledPID "Discrete PID (backward Euler) with a filtered derivative, clamping anti-windup and output limits"
  extends Pneumo.Control.PartialSampled;
  extends Pneumo.Control.PIDParameters;
  discrete Real ek(start = 0) "Sampled error (rad)";
  discrete Real Ik(start = 0) "Integral of the error (rad.s)";
  discrete Real Dk(start = 0) "Filtered error derivative (rad/s)";
  discrete Real vk(start = 0) "Output before the limits (N.m)";
equation
  when sample(t0, Ts) then
    ek = r - y;
    // Backward Euler: D_k = (Tf D_k-1 + (e_k - e_k-1)) / (Tf + Ts)
    Dk = (Tf*pre(Dk) + ek - pre(ek))/(Tf + Ts);
    // Conditional integration: the integral stops growing while the output is limited
    Ik = if abs(kp*ek + ki*(pre(Ik) + Ts*ek) + kd*Dk) > u_max then pre(Ik) else pre(Ik) + Ts*ek;
    vk = kp*ek + ki*Ik + kd*Dk;
    u_held = min(max(vk, -u_max), u_max);
  end when;
end SampledPID;
