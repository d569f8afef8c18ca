within Pneumo.Actuators.ForceLaws;
model TonduLopez "Static Tondu-Lopez law F = pi r0^2 P [a (1 - k eps)^2 - b] (the default)"
  extends Pneumo.Actuators.ForceLaws.PartialForceLaw;
equation
  K = 0;
  B = 0;
  F = Pneumo.Constants.pi*data.r0^2*p_gauge*(a_TL*(1 - data.k_TL*eps)^2 - b_TL);
end TonduLopez;
