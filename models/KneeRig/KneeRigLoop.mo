/* The ideal closed loop of the knee rig: the allocation reads the rig's
   pressures as they are and drives its valves directly (no sensor noise, no
   valve dead band, no delay); KneeRigHardwareLoop is the loop with them.
   The controller comes from the extending model. */
partial model KneeRigLoop "Knee rig with its reference, allocation and outputs; the controller comes from the extending model"
  extends KneeRigSetup;
equation
  // Torque command to valve voltages
  connect(alloc.u_flexor, rig.u_flexor);
  connect(alloc.u_extensor, rig.u_extensor);
  alloc.p_flexor = rig.p_flexor_meas;
  alloc.p_extensor = rig.p_extensor_meas;
end KneeRigLoop;
