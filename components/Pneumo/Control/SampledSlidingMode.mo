within Pneumo.Control;
block SampledSlidingMode "Sampled sliding-mode control with a boundary layer"
  extends Pneumo.Control.PartialSampled;
  extends Pneumo.Control.SlidingModeParameters;
  discrete Real sk(start = 0) "Sampled sliding variable (rad/s)";
equation
  when sample(t0, Ts) then
    sk = (dr - dy) + lambda*(r - y);
    u_held = min(max(kv*sk + k*min(max(sk/phi, -1), 1), -u_max), u_max);
  end when;
end SampledSlidingMode;
