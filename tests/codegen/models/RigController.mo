/* A controller as it runs on the knee rig (for the supervisor's fault-injection tests):
   the device's inputs are the encoder angle and the two muscle pressures, its outputs the
   two valve voltages (5 V closed). A PI on the angle, sampled at 1 kHz, with a pressure
   balance term; the valve commands are clamped to 0-10 V. */
model RigController "Knee-rig controller: angle and pressures in, valve voltages out"
  parameter Real theta_ref(unit = "rad") = 0.8 "Set point";
  parameter Real kp(unit = "V/rad") = 20 "Proportional gain";
  parameter Real ki(unit = "V/(rad.s)") = 5 "Integral gain";
  parameter Real kbal(unit = "V/Pa") = 2e-6 "Pressure balance gain";
  parameter Real Ts(unit = "s") = 1e-3 "Sample period";
  input Real theta(start = 0.5, unit = "rad") "Encoder angle";
  input Real p_flexor(start = 3e5, unit = "Pa") "Flexor pressure";
  input Real p_extensor(start = 3e5, unit = "Pa") "Extensor pressure";
  output Real u_flexor(unit = "V") "Flexor valve command";
  output Real u_extensor(unit = "V") "Extensor valve command";
  discrete Real err(start = 0) "Sampled angle error";
  discrete Real I(start = 0) "Integral of the error";
  discrete Real v(start = 0) "Held command offset";
equation
  when sample(0, Ts) then
    err = theta_ref - theta;
    I = pre(I) + Ts*err;
    v = kp*err + ki*I - kbal*(p_flexor - p_extensor);
  end when;
  u_flexor = min(max(5 + v, 0), 10);
  u_extensor = min(max(5 - v, 0), 10);
  annotation(experiment(StartTime = 0, StopTime = 1, Interval = 0.001));
end RigController;
