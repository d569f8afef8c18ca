within Pneumo;
package Mechanics "1-D mechanics: translational and rotational elements, the cable over a pulley, the shank"
  annotation(Documentation(info = "Flanges carry position and velocity (Pneumo.Interfaces.Flange_a/_b: s, v, flow f; RotFlange_a/_b: phi, w, flow tau). Only components with mass or inertia (Translational.Mass, Rotational.Inertia, Shank) and fixed points state the position and velocity of a node: every connected set of flanges needs exactly one of them (or a source that prescribes both). See docs/components.md."));
end Mechanics;
