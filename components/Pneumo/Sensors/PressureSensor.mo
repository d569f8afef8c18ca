within Pneumo.Sensors;
model PressureSensor "Pressure at a gas port, absolute or relative to a reference, with optional first-order dynamics"
  replaceable package Medium = Pneumo.Media.Air constrainedby Pneumo.Media.PartialMedium "Gas in the component (redeclare with a Pneumo.Media package)";
  parameter Pneumo.Types.Time T(min = 0) = 0 "Time constant of the first-order dynamics (0: ideal, no dynamics)"
    annotation(Evaluate = true);
  parameter Pneumo.Types.AbsolutePressure p_ref = 0 "Reference subtracted from the absolute pressure (0: absolute sensor; 101325 for gauge pressure)";
  parameter Pneumo.Types.AbsolutePressure p_start = 1e5 "Initial value of the lagged pressure (used only when T > 0)";
  Pneumo.Interfaces.GasPort port "Measured gas port (no flow)";
  Pneumo.Interfaces.RealOutput p "Measured pressure in Pa: absolute minus p_ref";
  Pneumo.Types.AbsolutePressure p_lag(start = p_start, fixed = T > 0) "Absolute pressure after the sensor dynamics";
equation
  // The sensor draws no gas; it sends out air at the reference temperature, which carries no weight in the mixing since no gas flows
  port.m_flow = 0;
  port.h_outflow = Medium.cp*Medium.T0;
  // Sensor dynamics: a first-order lag, or none
  if T > 0 then
    T*der(p_lag) = port.p - p_lag;
  else
    p_lag = port.p;
  end if;
  // Output relative to the reference
  p = p_lag - p_ref;
end PressureSensor;
