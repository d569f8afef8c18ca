within Pneumo.Sensors;
model ForceSensor "Load cell between two translational flanges: tension positive, with optional first-order dynamics, range and saturation"
  parameter Pneumo.Types.Time T(min = 0) = 0 "Time constant of the first-order dynamics (0: ideal, no dynamics)"
    annotation(Evaluate = true);
  parameter Pneumo.Types.Force f_min = 0 "Lower end of the measuring range; the output saturates there (seed: TJL-1, 0 to 300 N)";
  parameter Pneumo.Types.Force f_max = 300 "Upper end of the measuring range; the output saturates there (seed: TJL-1, 0 to 300 N)";
  parameter Pneumo.Types.Force f_start = 0 "Initial value of the lagged force (used only when T > 0)";
  Pneumo.Interfaces.Flange_a flange_a "First flange (e.g. the frame)";
  Pneumo.Interfaces.Flange_b flange_b "Second flange (e.g. the muscle)";
  Pneumo.Interfaces.RealOutput f "Measured force in N, tension positive, limited to [f_min, f_max]";
  Pneumo.Types.Force f_true "Force transmitted through the sensor, tension positive (= flange_b.f = -flange_a.f)";
  Pneumo.Types.Force f_lag(start = f_start, fixed = T > 0) "Force after the sensor dynamics, before saturation";
equation
  // A rigid sensor: both flanges at the same position
  flange_a.s = flange_b.s;
  // No mass: equal and opposite cut forces; tension pulls flange_b towards +s
  flange_a.f + flange_b.f = 0;
  f_true = flange_b.f;
  // Sensor dynamics: a first-order lag, or none
  if T > 0 then
    T*der(f_lag) = f_true - f_lag;
  else
    f_lag = f_true;
  end if;
  // Output saturates at the ends of the range (continuous: no events)
  f = noEvent(min(f_max, max(f_min, f_lag)));
  assert(f_min < f_max, "ForceSensor: f_min must be below f_max");
end ForceSensor;
