within Pneumo.Control;
block SlidingMode "Sliding-mode control with a boundary layer"
  extends Pneumo.Control.PartialController;
  extends Pneumo.Control.SlidingModeParameters;
  Real s(unit = "rad/s") "Sliding variable";
equation
  s = de + lambda*e;
  // sat(s/phi) instead of sign(s): continuous inside the boundary layer
  u = noEvent(min(max(kv*s + k*min(max(s/phi, -1), 1), -u_max), u_max));
end SlidingMode;
