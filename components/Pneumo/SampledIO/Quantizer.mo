within Pneumo.SampledIO;
block Quantizer "Sampled quantiser: at each sample the input rounded down to a whole number of quanta, as an encoder reports its count times its resolution"
  extends Pneumo.SampledIO.PartialSampledBlock;
  parameter Real resolution(min = 0) = 0 "Quantum (for a 17-bit encoder 2 pi / 2^17 = 4.79e-5 rad); 0: the input unchanged";
equation
  // floor() is evaluated only at the sample instants: no event at the count boundaries
  when sample(t0, Ts) then
    y = if resolution > 0 then resolution*floor(u/resolution) else u;
  end when;
end Quantizer;
