within Pneumo.Control;
block SampledFuzzyPD "Mamdani fuzzy PD controller, sampled, with the error rate as a backward difference"
  extends Pneumo.Control.PartialSampled;
  extends Pneumo.Control.FuzzyPDParameters;
  Pneumo.Control.FuzzyInference fuzzy;
  discrete Real ek(start = 0) "Sampled error (rad)";
  discrete Real dek(start = 0) "Error rate by backward difference (rad/s)";
  discrete Real en_held(start = 0) "Normalised error held between samples";
  discrete Real den_held(start = 0) "Normalised error rate held between samples";
equation
  fuzzy.en = en_held;
  fuzzy.den = den_held;
  // The inference reads the held inputs; the output uses this sample's inference
  when sample(t0, Ts) then
    ek = r - y;
    dek = (ek - pre(ek))/Ts;
    en_held = ke*ek;
    den_held = kde*dek;
    u_held = min(max(ku*fuzzy.v, -u_max), u_max);
  end when;
end SampledFuzzyPD;
