within Pneumo.Media;
partial package PartialMedium "Interface of an ideal gas with constant heat capacities: the constants and functions every gas component uses; a medium extends it and gives R and kappa"
  constant String mediumName = "" "Name of the gas";
  // Ideal-gas constants (given by the extending medium)
  constant Pneumo.Types.SpecificHeatCapacity R "Specific gas constant, R_molar/M";
  constant Real kappa(unit = "1") "Isentropic exponent cp/cv, constant";
  constant Pneumo.Types.SpecificHeatCapacity cp = kappa*R/(kappa - 1) "Specific heat capacity at constant pressure";
  constant Pneumo.Types.SpecificHeatCapacity cv = R/(kappa - 1) "Specific heat capacity at constant volume";
  // Dynamic viscosity by Sutherland's law mu = mu_ref (T/T_mu_ref)^1.5 (T_mu_ref + S_mu)/(T + S_mu)
  constant Real mu_ref(unit = "Pa.s") "Dynamic viscosity at T_mu_ref";
  constant Pneumo.Types.Temperature T_mu_ref = 273.15 "Reference temperature of Sutherland's law";
  constant Pneumo.Types.Temperature S_mu "Sutherland constant";
  // Reference state of the ISO 6358-1 flow law (ISO 8778 standard reference atmosphere)
  constant Pneumo.Types.Temperature T0 = 293.15 "ISO 6358-1 reference temperature (20 degC)";
  constant Pneumo.Types.AbsolutePressure p0 = 1e5 "ISO 6358-1 reference pressure (100 kPa)";
  constant Pneumo.Types.Density rho0 "Density of the gas at the reference state, which converts the flow law's ANR volume flow into mass flow";

  function specificEnthalpy "Specific enthalpy h = cp T (zero at 0 K)"
    input Pneumo.Types.Temperature T "Temperature";
    output Pneumo.Types.SpecificEnthalpy h "Specific enthalpy";
  algorithm
    h := cp*T;
  end specificEnthalpy;

  function temperature_h "Temperature from the specific enthalpy, T = h/cp"
    input Pneumo.Types.SpecificEnthalpy h "Specific enthalpy";
    output Pneumo.Types.Temperature T "Temperature";
  algorithm
    T := h/cp;
  end temperature_h;

  function density "Density of the ideal gas, p/(R T)"
    input Pneumo.Types.AbsolutePressure p "Absolute pressure";
    input Pneumo.Types.Temperature T "Temperature";
    output Pneumo.Types.Density d "Density";
  algorithm
    d := p/(R*T);
  end density;

  function speedOfSound "Speed of sound of the ideal gas, sqrt(kappa R T)"
    input Pneumo.Types.Temperature T "Temperature";
    output Pneumo.Types.Velocity a "Speed of sound";
  algorithm
    a := sqrt(kappa*R*T);
  end speedOfSound;

  function dynamicViscosity "Dynamic viscosity by Sutherland's law"
    input Pneumo.Types.Temperature T "Temperature";
    output Real mu(unit = "Pa.s") "Dynamic viscosity";
  algorithm
    mu := mu_ref*(T/T_mu_ref)^1.5*(T_mu_ref + S_mu)/(T + S_mu);
  end dynamicViscosity;
  annotation(Documentation(info = "Components declare replaceable package Medium = Pneumo.Media.Air constrainedby Pneumo.Media.PartialMedium and read Medium.R, Medium.cp, Medium.specificEnthalpy(T) and so on; redeclare package Medium = Pneumo.Media.Nitrogen swaps the gas. cp and cv follow from R and kappa."));
end PartialMedium;
