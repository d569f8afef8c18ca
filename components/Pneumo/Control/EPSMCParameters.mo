within Pneumo.Control;
partial block EPSMCParameters "Parameters and the model-torque input of the extended proxy-based sliding mode control, shared by EPSMC and SampledEPSMC"
  parameter Pneumo.Types.Inertia J = 0.1 "Inertia of the joint as the controller knows it";
  parameter Real Kp(unit = "1/s2") = 400 "Proxy coupling stiffness";
  parameter Real H(unit = "1/s") = 20 "Sliding-surface slope";
  parameter Real I(unit = "1/s2") = 50 "Integral gain of the manifolds";
  parameter Real Gamma(unit = "rad/s2") = 50 "Switching gain of the proxy";
  parameter Real m_p(unit = "1") = 1 "Proxy mass (relative)";
  parameter Real phi(unit = "rad/s", min = 1e-12) = 0.01 "Boundary layer on sigma_p";
  parameter Pneumo.Types.Angle p_start = 0 "Initial proxy angle (start it at the initial joint angle)";
  Pneumo.Interfaces.RealInput tau_model "Model-based torque acting on the joint besides u (gravity, passive muscle forces), N.m";
end EPSMCParameters;
