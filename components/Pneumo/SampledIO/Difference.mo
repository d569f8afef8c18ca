within Pneumo.SampledIO;
block Difference "Filtered backward difference: the rate of a sampled signal (an encoder's velocity), y_k = (Tf y_k-1 + u_k - u_k-1) / (Tf + Ts)"
  extends Pneumo.SampledIO.PartialSampledBlock;
  parameter Pneumo.Types.Time Tf(min = 0) = 0 "Time constant of the first-order filter (0: the plain difference)";
  parameter Real u_start = 0 "Input taken as the sample before the first";
  discrete Real u_last(start = u_start) "The input at the previous sample";
equation
  when sample(t0, Ts) then
    u_last = u;
    y = (Tf*pre(y) + u - pre(u_last))/(Tf + Ts);
  end when;
end Difference;
