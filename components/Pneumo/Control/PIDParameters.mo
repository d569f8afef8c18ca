within Pneumo.Control;
partial block PIDParameters "Gains of the PID controller, shared by PID and SampledPID"
  parameter Real kp(unit = "N.m/rad") = 20 "Proportional gain";
  parameter Real ki(unit = "N.m/(rad.s)") = 10 "Integral gain";
  parameter Real kd(unit = "N.m.s/rad") = 1 "Derivative gain";
  parameter Pneumo.Types.Time Tf(min = 0) = 0.01 "Time constant of the derivative filter";
end PIDParameters;
