within Pneumo.SampledIO;
partial block PartialSampledBlock "One input sampled every Ts, one output held between samples"
  parameter Pneumo.Types.Time Ts(min = 0) = 1e-3 "Sample period (1 kHz, the rig's real-time rate)";
  parameter Pneumo.Types.Time t0 = 0 "Time of the first sample";
  parameter Real y_start = 0 "Output before the first sample";
  Pneumo.Interfaces.RealInput u "Input signal";
  Pneumo.Interfaces.RealOutput y(start = y_start) "Output, held between samples";
end PartialSampledBlock;
