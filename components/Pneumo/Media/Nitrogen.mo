within Pneumo.Media;
package Nitrogen "Nitrogen N2 as an ideal gas with constant heat capacities"
  extends Pneumo.Media.PartialMedium(
    mediumName = "Nitrogen",
    R = 296.80,
    kappa = 1.4,
    mu_ref = 1.663e-5,
    S_mu = 107,
    rho0 = p0/(R*T0));
  annotation(Documentation(info = "R = 8.314462618 J/(mol.K) / 0.0280134 kg/mol = 296.80 J/(kg.K) (CODATA 2018 molar gas constant; molar mass of N2 from the IUPAC atomic weight 14.0067). kappa = 1.4, so cp = 1038.8 J/(kg.K) (NIST Chemistry WebBook: 1.040 kJ/(kg.K) at 300 K, 1 bar). Sutherland's law with mu = 1.663e-5 Pa.s at 273.15 K and S = 107 K (White, Viscous Fluid Flow, Table 1-2). rho0 = p0/(R*T0) = 1.1493 kg/m3, the ideal-gas density at the ISO 6358-1 reference state."));
end Nitrogen;
