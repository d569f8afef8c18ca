within Pneumo.Actuators.Data;
record ThreeElementSeedSet32 "The seed paper's three-element coefficients, set (32): NON-PHYSICAL, kept only to reproduce the paper"
  parameter Real F0(unit = "N") = 194.8 "Contractile element F = F0 + F1*P, P in bar gauge (seed eq 32; F(0 bar) = 194.8 N is not physical)";
  parameter Real F1(unit = "N") = 204.0 "Contractile element slope, N per bar gauge (seed eq 32)";
  parameter Real K0_low(unit = "N/m") = -63382 "Spring K = K0_low + K1_low*P for P below P_K, P in bar (seed eq 32; negative stiffness)";
  parameter Real K1_low(unit = "N/m") = 25085 "Spring slope per bar, low branch (seed eq 32)";
  parameter Real K0_high(unit = "N/m") = -16352 "Spring K = K0_high + K1_high*P for P above P_K (seed eq 32; negative stiffness)";
  parameter Real K1_high(unit = "N/m") = -787.9 "Spring slope per bar, high branch (seed eq 32)";
  parameter Real P_K(unit = "1") = 2 "Pressure in bar gauge where the spring branches switch (seed eq 32; K jumps there)";
  parameter Real B0_inflation(unit = "N.s/m") = -6275 "Damping B = B0 + B1*P while inflating/contracting, P in bar (seed eq 32; negative over 0.6 to 6 bar)";
  parameter Real B1_inflation(unit = "N.s/m") = 946.4 "Inflation damping slope per bar (seed eq 32)";
  parameter Real B0_deflation(unit = "N.s/m") = 763.9 "Damping while deflating/relaxing (seed eq 32)";
  parameter Real B1_deflation(unit = "N.s/m") = -91.04 "Deflation damping slope per bar (seed eq 32)";
  parameter Pneumo.Types.Velocity v_blend = 1e-3 "Contraction velocity over which inflation and deflation damping are blended (tanh; not in the seed)";
  annotation(Documentation(info = "Seed paper, eq (2)-(6) with set (32): M x'' + B(P) x' + K(P) x = F(P) - M g, x the contraction in m from the relaxed length, P in bar gauge. K is negative for all 0.6 to 6 bar and discontinuous at 2 bar; B for inflation is negative; F(0) = 194.8 N. See docs/physics.md, Where the seed paper is wrong. Use ThreeElementSerres2009 for a physical model."));
end ThreeElementSeedSet32;
