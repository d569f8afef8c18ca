within Pneumo.Lines;
function frictionFactorTimesRe "Darcy friction factor times the Reynolds number, lambda*Re, of a round tube: laminar 64, Haaland turbulent, a C1 blend between Re_lam and Re_turb"
  input Real Re(unit = "1") "Reynolds number (>= 0)";
  input Real roughness_rel(unit = "1") "Relative roughness (absolute roughness / inner diameter)";
  input Real Re_lam(unit = "1") = 2000 "Upper end of laminar flow";
  input Real Re_turb(unit = "1") = 4000 "Lower end of turbulent flow";
  output Real lambdaRe(unit = "1") "lambda*Re";
protected
  Real lambda_t(unit = "1") "Haaland friction factor at Re";
  Real s(unit = "1") "Position in the transition band, 0-1";
  Real w(unit = "1") "Weight of the turbulent law (smoothstep of s)";
algorithm
  if Re <= Re_lam then
    // Hagen-Poiseuille: lambda = 64/Re, so lambda*Re = 64, regular at zero flow
    lambdaRe := 64;
  else
    // Haaland 1983: 1/sqrt(lambda) = -1.8 log10((eps/d/3.7)^1.11 + 6.9/Re); Blasius 0.316 Re^-0.25 for a smooth tube below 1e5 agrees within 3 %
    lambda_t := 1/(1.8*log10((roughness_rel/3.7)^1.11 + 6.9/Re))^2;
    // Smoothstep from the laminar to the turbulent law across the transition band (C1 at both ends)
    s := min(1, (Re - Re_lam)/(Re_turb - Re_lam));
    w := s*s*(3 - 2*s);
    lambdaRe := (1 - w)*64 + w*lambda_t*Re;
  end if;
end frictionFactorTimesRe;
