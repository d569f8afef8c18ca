within Pneumo.Actuators.ForceLaws;
model ThreeElement "Three-element dynamic law: contractile element (Tondu-Lopez at eps = 0), spring K(P) and damper B(P) with positive, continuous coefficients (Serres 2009)"
  extends Pneumo.Actuators.ForceLaws.PartialForceLaw;
  parameter Pneumo.Actuators.Data.ThreeElementSerres2009 coefficients "Spring and damper coefficients";
protected
  Real B_relaxation(unit = "N.s/m") "Damping while relaxing";
equation
  K = noEvent(if p_gauge <= coefficients.P_K then coefficients.K0_low + coefficients.K1_low*p_gauge else coefficients.K0_high + coefficients.K1_high*p_gauge);
  B_relaxation = noEvent(if p_gauge <= coefficients.P_B then coefficients.B0_relaxation else coefficients.B2_relaxation + coefficients.B1_relaxation*p_gauge);
  // Damping blended smoothly by direction, from relaxation to contraction
  B = B_relaxation + (coefficients.B_contraction - B_relaxation)*(1 + tanh(x_dot/coefficients.v_blend))/2;
  F = Pneumo.Constants.pi*data.r0^2*p_gauge*(a_TL - b_TL) - K*x - B*x_dot;
end ThreeElement;
