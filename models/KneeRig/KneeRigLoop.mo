/* The ideal closed loop of the knee rig: the allocation reads the rig's
   pressures as they are and drives its valves directly (no sensor noise, no
   valve dead band, no delay); KneeRigHardwareLoop is the loop with them.
   The controller is replaceable: a variant names it, e.g.
     model KneeRigPID = KneeRigLoop(redeclare model Controller =
       Pneumo.Control.SampledPID(kp = 60, ki = 100, kd = 3, Tf = 0.01, u_max = 40, Ts = 1e-3));
   It reads the reference and the rig's angle and velocity and commands the joint torque. */
partial model KneeRigLoop "Knee rig with its reference, allocation and outputs; the controller replaceable"
  extends KneeRigSetup;
  replaceable model Controller = Pneumo.Control.SampledPID constrainedby Pneumo.Control.PartialController
    "Controller of the knee torque: reference r, dr, ddr and measurement y, dy in, torque command u out";
  Controller ctrl "Controller";
equation
  // Torque command to valve voltages
  connect(alloc.u_flexor, rig.u_flexor);
  connect(alloc.u_extensor, rig.u_extensor);
  alloc.p_flexor = rig.p_flexor_meas;
  alloc.p_extensor = rig.p_extensor_meas;
  // The controller tracks the reference with the rig's angle and the joint's velocity
  ctrl.r = theta_d;
  ctrl.dr = dtheta_d;
  ctrl.ddr = ddtheta_d;
  ctrl.y = rig.theta_meas;
  ctrl.dy = rig.shank.w;
  alloc.tau = ctrl.u;
end KneeRigLoop;
