within Pneumo.Mechanics;
model CablePulley "Elastic cable wound on a pulley: couples a translational flange to a rotational one; pulls only and can go slack"
  parameter Pneumo.Types.Length r = 0.03 "Pulley radius, the moment arm of the cable about the joint axis (seed: 30 mm)";
  parameter Integer sense = 1
    "Winding sense: +1 when the tension turns the pulley towards +phi (a flexor cable), -1 towards -phi (an extensor cable)";
  parameter Pneumo.Types.Position s_taut = 0 "Position of flange_a at which the cable is just taut while flange_b.phi = 0";
  parameter Pneumo.Types.TranslationalSpringConstant k = 2e6
    "Cable stiffness E*A/L (3 mm steel wire rope: about 100 GPa on 3.9 mm2 of metal over 0.2 m)";
  parameter Pneumo.Types.TranslationalDampingConstant d = 200 "Cable damping (d/k = 0.1 ms)";
  Pneumo.Interfaces.Flange_a flange_a "Free end of the cable (the muscle side); the cable runs from here towards +s onto the pulley";
  Pneumo.Interfaces.RotFlange_b flange_b "Pulley, fixed to the joint";
  Pneumo.Types.Position stretch "Elongation of the cable beyond its taut length (negative while slack)";
  Pneumo.Types.Velocity stretch_rate "Rate of elongation, der(stretch)";
  Pneumo.Types.Force tension "Cable tension (never negative)";
equation
  // Geometry: the free end moving away from the pulley stretches the cable; turning the pulley in its pulling sense pays cable out
  stretch = s_taut - flange_a.s - sense*r*flange_b.phi;
  stretch_rate = der(stretch);
  // A cable pulls only: elastic and damped while stretched (total clamped at zero), nothing while slack.
  // Just taut (stretch = 0) counts as stretched: a cable that starts exactly taut, as the rig's do,
  // has a root function at exactly zero, which IDA cannot see leave zero; the clamped taut branch is
  // still right if it then goes slack, the slack branch would be wrong if it then stretches. The
  // elastic term comes first in max(): at the tie (taut, at rest) it gives the derivative, so that
  // Newton's method sees the cable's stiffness there
  tension = if stretch >= 0 then noEvent(max(k*stretch + d*stretch_rate, 0)) else 0;
  // The tension pulls the free end towards the pulley and turns the pulley in its pulling sense
  flange_a.f = -tension;
  flange_b.tau = -sense*r*tension;
  assert(sense == 1 or sense == -1, "CablePulley: sense must be +1 or -1");
end CablePulley;
