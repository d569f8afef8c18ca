within Pneumo.Media;
package Air "Dry air as an ideal gas with constant heat capacities, and the ISO 6358-1 reference state (the default medium)"
  extends Pneumo.Media.PartialMedium(
    mediumName = "Air",
    R = 287.05,
    kappa = 1.4,
    mu_ref = 1.716e-5,
    S_mu = 110.4,
    rho0 = 1.185);
  annotation(Documentation(info = "R = 287.05 J/(kg.K): ISO 2533 standard atmosphere, 8.31432 J/(mol.K) / 0.0289644 kg/mol = 287.053, rounded. kappa = 1.4 near room temperature, so cp = 1004.675 and cv = 717.625 J/(kg.K). Sutherland's law with mu = 1.716e-5 Pa.s at 273.15 K and S = 110.4 K (White, Viscous Fluid Flow, Table 1-2). rho0 = 1.185 kg/m3 is the value fixed by ISO 6358-1 and ISO 8778 (65 % relative humidity), not p0/(R*T0) = 1.1884 of dry air: the standard uses it to convert its volumetric (ANR) flow into mass flow, so the same number is used here."));
end Air;
