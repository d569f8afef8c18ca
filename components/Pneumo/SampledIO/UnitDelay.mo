within Pneumo.SampledIO;
block UnitDelay "One-sample delay: the output at sample k is the input of sample k - 1 (a computation delay); on = 0 passes the sample through"
  extends Pneumo.SampledIO.PartialSampledBlock;
  parameter Real on(min = 0, max = 1) = 1 "1: delay by one sample; 0: the sample unchanged";
  discrete Real u_last(start = y_start) "The input at the previous sample";
equation
  when sample(t0, Ts) then
    u_last = u;
    y = if on > 0.5 then pre(u_last) else u;
  end when;
end UnitDelay;
