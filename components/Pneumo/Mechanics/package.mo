within Pneumo;
package Mechanics "1-D mechanics: translational and rotational elements, the cable over a pulley, the shank"
  annotation(Documentation(info = "Flanges are those of the Modelica Standard Library (Pneumo.Interfaces.Flange_a/_b: s, flow f; RotFlange_a/_b: phi, flow tau), so Pneumo components connect to Modelica.Mechanics.Translational and Rotational ones. Velocities are computed inside the components that need them, as der(s) (Mass: v = der(s); compliant elements: v_rel = der(s_rel)); index reduction handles positions tied by a rigid coupling. See docs/components.md."));
end Mechanics;
