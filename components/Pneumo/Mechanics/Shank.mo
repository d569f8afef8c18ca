within Pneumo.Mechanics;
model Shank "Shank and foot swinging about the knee: inertia and gravity from Winter's anthropometric table, a load at its end, viscous and (smoothed) Coulomb joint friction"
  parameter Pneumo.Types.Mass M_body = 75 "Body mass of the wearer";
  parameter Pneumo.Types.Length H_body = 1.8 "Body height of the wearer";
  parameter Real m_frac(unit = "1") = 0.061 "Segment mass / body mass (Winter Table 4.1, foot and leg)";
  parameter Real L_frac(unit = "1") = 0.246 "Segment length (knee to ankle) / body height (Winter Table 4.1, leg)";
  parameter Real com_frac(unit = "1") = 0.606 "Distance knee to centre of mass / segment length (Winter Table 4.1, foot and leg)";
  parameter Real gyr_frac(unit = "1") = 0.735 "Radius of gyration about the knee / segment length (Winter Table 4.1, foot and leg)";
  parameter Pneumo.Types.Mass m = m_frac*M_body "Mass of shank and foot";
  parameter Pneumo.Types.Length L = L_frac*H_body "Segment length, knee to ankle";
  parameter Pneumo.Types.Length l_com = com_frac*L "Distance from the knee to the centre of mass of shank and foot";
  parameter Pneumo.Types.Inertia J_segment = m*(gyr_frac*L)^2 "Moment of inertia of shank and foot about the knee";
  parameter Pneumo.Types.Mass m_load = 0 "Point mass hung on the shank (the seed's experiments: 1 to 4 kg)";
  parameter Pneumo.Types.Length l_load = L "Distance from the knee to the load (default: the end of the segment)";
  parameter Pneumo.Types.Inertia J_add = 0 "Further inertia about the knee (exoskeleton link, pulley)";
  parameter Pneumo.Types.RotationalDampingConstant d = 0.1 "Viscous friction of the joint";
  parameter Pneumo.Types.Torque tau_coulomb(min = 0) = 0 "Coulomb friction of the joint (0: none), smoothed as tau_coulomb tanh(w / w_coulomb), without events";
  parameter Pneumo.Types.AngularVelocity w_coulomb(min = 1e-12) = 0.01 "Velocity over which the Coulomb friction changes sign (tanh scale)";
  parameter Pneumo.Types.Angle theta_down = 0
    "Knee angle at which the shank hangs vertically down: 0 with the thigh vertical (default), pi/2 for a seated wearer with the thigh horizontal";
  parameter Pneumo.Types.Acceleration g = Pneumo.Constants.g_n "Acceleration of gravity";
  parameter Pneumo.Types.Angle phi_start = 0 "Initial knee angle";
  parameter Pneumo.Types.AngularVelocity w_start = 0 "Initial knee angular velocity";
  parameter Pneumo.Types.Inertia J = J_segment + m_load*l_load^2 + J_add "Total moment of inertia about the knee";
  parameter Pneumo.Types.Torque mgl = (m*l_com + m_load*l_load)*g "Largest gravity torque (segment horizontal)";
  Pneumo.Interfaces.RotFlange_a flange "Knee: angle theta (0 fully extended, rising with flexion) and the torque applied to the shank";
  Pneumo.Types.Angle phi(start = phi_start, fixed = true) "Knee angle theta (state)";
  Pneumo.Types.AngularVelocity w(start = w_start, fixed = true) "Knee angular velocity (state)";
  Pneumo.Types.AngularAcceleration a "Knee angular acceleration";
  Pneumo.Types.Torque tau_gravity "Gravity torque on shank, foot and load about the knee, positive towards flexion";
  Pneumo.Types.Torque tau_friction "Friction torque of the joint, opposing the motion";
equation
  // The flange turns with the shank
  flange.phi = phi;
  // Gravity pulls the centre of mass towards the hanging position theta_down
  tau_gravity = -mgl*sin(phi - theta_down);
  // Viscous joint friction, and Coulomb friction as a smooth sign function (no stick events)
  tau_friction = d*w + tau_coulomb*tanh(w/w_coulomb);
  // Euler's law about the knee axis (the thigh is fixed)
  w = der(phi);
  a = der(w);
  J*a = flange.tau + tau_gravity - tau_friction;
end Shank;
