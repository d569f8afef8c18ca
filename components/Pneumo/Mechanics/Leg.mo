within Pneumo.Mechanics;
model Leg "Thigh and shank (with foot) swinging about a fixed hip in the sagittal plane: a double pendulum from Winter's anthropometric table, viscous joint friction"
  parameter Pneumo.Types.Mass M_body = 75 "Body mass of the wearer";
  parameter Pneumo.Types.Length H_body = 1.8 "Body height of the wearer";
  parameter Pneumo.Types.Mass m1 = 0.100*M_body "Thigh mass (Winter Table 4.1: 0.100 of the body mass)";
  parameter Pneumo.Types.Length L1 = 0.245*H_body "Thigh length, hip to knee (Winter: 0.245 of the body height)";
  parameter Pneumo.Types.Length l1c = 0.433*L1 "Hip to the thigh's centre of mass (Winter: 0.433 of its length)";
  parameter Pneumo.Types.Inertia J1 = m1*(0.540*L1)^2 "Thigh's moment of inertia about the hip (Winter: radius of gyration 0.540 of its length)";
  parameter Pneumo.Types.Mass m2 = 0.061*M_body "Shank and foot mass (Winter: 0.061)";
  parameter Pneumo.Types.Length L2 = 0.246*H_body "Shank length, knee to ankle (Winter: 0.246)";
  parameter Pneumo.Types.Length l2c = 0.606*L2 "Knee to the centre of mass of shank and foot (Winter: 0.606)";
  parameter Pneumo.Types.Inertia J2 = m2*(0.735*L2)^2 "Moment of inertia of shank and foot about the knee (Winter: radius of gyration 0.735)";
  parameter Pneumo.Types.RotationalDampingConstant d_hip = 0.1 "Viscous friction of the hip";
  parameter Pneumo.Types.RotationalDampingConstant d_knee = 0.1 "Viscous friction of the knee";
  parameter Pneumo.Types.Acceleration g = Pneumo.Constants.g_n "Acceleration of gravity";
  parameter Pneumo.Types.Angle hip_start = 0 "Initial hip flexion";
  parameter Pneumo.Types.Angle knee_start = 0 "Initial knee flexion";
  Pneumo.Interfaces.RotFlange_a hip "Hip: flexion angle of the thigh from the vertical (forward positive) and the torque on the thigh from the pelvis";
  Pneumo.Interfaces.RotFlange_a knee "Knee: flexion angle of the shank relative to the thigh (0 extended) and the torque on the shank from the thigh (the thigh takes its reaction)";
  Pneumo.Types.Angle theta_hip(start = hip_start, fixed = true) "Hip flexion (state)";
  Pneumo.Types.AngularVelocity w_hip(start = 0, fixed = true) "Hip angular velocity (state)";
  Pneumo.Types.Angle theta_knee(start = knee_start, fixed = true) "Knee flexion (state)";
  Pneumo.Types.AngularVelocity w_knee(start = 0, fixed = true) "Knee angular velocity (state)";
  Pneumo.Types.Angle a_thigh "Thigh's angle from the vertical, forward positive (= theta_hip)";
  Pneumo.Types.Angle a_shank "Shank's angle from the vertical, forward positive (= theta_hip - theta_knee)";
  Pneumo.Types.AngularVelocity w_shank "Shank's absolute angular velocity";
  Pneumo.Types.AngularAcceleration alpha_thigh "Thigh's angular acceleration";
  Pneumo.Types.AngularAcceleration alpha_shank "Shank's absolute angular acceleration";
  Pneumo.Types.Torque tau_hip "Hip torque after friction";
  Pneumo.Types.Torque tau_knee "Knee torque after friction";
equation
  // Joint angles at the flanges; absolute segment angles
  hip.phi = theta_hip;
  knee.phi = theta_knee;
  w_hip = der(theta_hip);
  w_knee = der(theta_knee);
  a_thigh = theta_hip;
  a_shank = theta_hip - theta_knee;
  w_shank = w_hip - w_knee;
  alpha_thigh = der(w_hip);
  alpha_shank = alpha_thigh - der(w_knee);
  tau_hip = hip.tau - d_hip*w_hip;
  tau_knee = knee.tau - d_knee*w_knee;
  // Lagrange's equations of the double pendulum in the absolute angles; the hip torque turns the
  // thigh, the knee torque turns the shank back (towards flexion) and the thigh forward
  (J1 + m2*L1^2)*alpha_thigh + m2*L1*l2c*(cos(a_thigh - a_shank)*alpha_shank + sin(a_thigh - a_shank)*w_shank^2)
    + (m1*l1c + m2*L1)*g*sin(a_thigh) = tau_hip + tau_knee;
  J2*alpha_shank + m2*L1*l2c*(cos(a_thigh - a_shank)*alpha_thigh - sin(a_thigh - a_shank)*w_hip^2)
    + m2*l2c*g*sin(a_shank) = -tau_knee;
end Leg;
