within Pneumo.Actuators.Data;
record ThreeElementSerres2009 "Spring and damper coefficients of the three-element muscle model, positive and continuous (Serres et al. 2009)"
  parameter Real K0_low(unit = "N/m") = 32.7e3 "Spring, low-pressure branch: K = K0_low + K1_low*P (Serres 2009: 32.7 N/mm)";
  parameter Real K1_low(unit = "N/(m.Pa)") = -0.0321 "Spring, low-pressure branch slope (Serres 2009: -0.0321 N/mm per kPa)";
  parameter Real K0_high(unit = "N/m") = 17e3 "Spring, high-pressure branch: K = K0_high + K1_high*P (Serres 2009: 17 N/mm)";
  parameter Real K1_high(unit = "N/(m.Pa)") = 0.0179 "Spring, high-pressure branch slope (Serres 2009: 0.0179 N/mm per kPa)";
  parameter Pneumo.Types.Pressure P_K = 314e3 "Gauge pressure where the spring branches meet (Serres 2009: 314 kPa; continuous there)";
  parameter Real B_contraction(unit = "N.s/m") = 2.90e3 "Damping while contracting (Serres 2009: 2.90 N.s/mm)";
  parameter Real B0_relaxation(unit = "N.s/m") = 1.57e3 "Damping while relaxing, up to P_B (Serres 2009: 1.57 N.s/mm)";
  parameter Real B1_relaxation(unit = "N.s/(m.Pa)") = 0.00338 "Relaxation damping slope above P_B (Serres 2009: 0.00338 N.s/mm per kPa)";
  parameter Real B2_relaxation(unit = "N.s/m") = 0.311e3 "Relaxation damping intercept above P_B (Serres 2009: 0.311 N.s/mm)";
  parameter Pneumo.Types.Pressure P_B = 372e3 "Gauge pressure above which relaxation damping rises (Serres 2009: 372 kPa; continuous there)";
  parameter Pneumo.Types.Velocity v_blend = 1e-3
    "Contraction velocity over which the damping passes smoothly from relaxation to contraction (tanh blend; an engineering choice)";
  annotation(Documentation(info = "Serres J. L., Reynolds D. B., Phillips C. A., Gerschutz M. J., Repperger D. W., Characterisation of a phenomenological model for commercial pneumatic muscle actuators, Computer Methods in Biomechanics and Biomedical Engineering 12(4), 2009 (PubMed 19675979); numbers as in docs/physics.md, Muscle force models, with P the gauge pressure. The fits cover 150 to 550 kPa; outside they are extrapolated.) The contractile element F(P) is taken from the Tondu-Lopez fit at zero contraction (see Muscle)."));
end ThreeElementSerres2009;
