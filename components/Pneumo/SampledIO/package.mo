within Pneumo;
package SampledIO "What a real-time controller's sampled inputs and outputs do to its signals: encoder quantisation, sensor noise, valve dead band and hysteresis, a one-sample delay, a filtered difference"
  annotation(Documentation(info = "Each block samples its input u every Ts from t0 (exact time events) and holds its output y between samples. Their parameters default to the ideal signal (no quantum, no noise, no dead band, no delay) where a default exists. See docs/components.md."));
end SampledIO;
