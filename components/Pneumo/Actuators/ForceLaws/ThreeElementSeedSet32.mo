within Pneumo.Actuators.ForceLaws;
model ThreeElementSeedSet32 "The three-element law with the seed paper's parameter set (32), P in bar gauge: NON-PHYSICAL (negative stiffness and damping), for reproducing the paper only"
  extends Pneumo.Actuators.ForceLaws.PartialForceLaw;
  parameter Pneumo.Actuators.Data.ThreeElementSeedSet32 coefficients "The seed paper's set (32)";
equation
  K = noEvent(if p_gauge/1e5 <= coefficients.P_K then coefficients.K0_low + coefficients.K1_low*p_gauge/1e5 else coefficients.K0_high + coefficients.K1_high*p_gauge/1e5);
  B = coefficients.B0_deflation + coefficients.B1_deflation*p_gauge/1e5
    + (coefficients.B0_inflation + coefficients.B1_inflation*p_gauge/1e5 - coefficients.B0_deflation - coefficients.B1_deflation*p_gauge/1e5)*(1 + tanh(x_dot/coefficients.v_blend))/2;
  F = coefficients.F0 + coefficients.F1*p_gauge/1e5 - K*x - B*x_dot;
end ThreeElementSeedSet32;
