within Pneumo.Sources;
model FixedPressure "Ideal source of constant absolute pressure and temperature (infinite reservoir)"
  extends Pneumo.Interfaces.PartialOnePort;
  parameter Pneumo.Types.AbsolutePressure p = 6e5
    "Absolute pressure imposed at the port (6 bar absolute supply)";
  parameter Pneumo.Types.Temperature T = Medium.T0
    "Temperature of the gas delivered by the reservoir (default: ISO 6358-1 reference temperature, 293.15 K)";
equation
  // The reservoir imposes its pressure; the mass flow is whatever the circuit takes
  port.p = p;
  // Gas leaving the reservoir carries the reservoir's enthalpy; what enters it is absorbed
  port.h_outflow = Medium.cp*T;
end FixedPressure;
