within Pneumo.Types;
type MuscleForceModel = enumeration(
    TonduLopez "Static Tondu-Lopez model: F = pi r0^2 P [a (1 - k eps)^2 - b]",
    ThreeElement "Three-element dynamic model: contractile element, spring K(P) and damper B(P) with positive, continuous coefficients (Serres 2009)",
    Table "Static map F(P, eps) interpolated bilinearly in a CSV table",
    ThreeElementSeedSet32 "The three-element model with the seed paper's parameter set (32): non-physical (negative stiffness and damping), for reproducing the paper only")
  "Force model of a pneumatic muscle";
