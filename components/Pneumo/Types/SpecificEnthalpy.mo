within Pneumo.Types;
type SpecificEnthalpy = Real(unit = "J/kg", nominal = 3e5, start = Pneumo.Media.Air.cp*Pneumo.Media.Air.T0) "Specific enthalpy (of air: cp*T, zero at 0 K; starts at the reference temperature's)";
