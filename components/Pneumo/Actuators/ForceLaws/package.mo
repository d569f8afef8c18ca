within Pneumo.Actuators;
package ForceLaws "Force laws of the pneumatic muscle, replaceable in Actuators.Muscle (redeclare model ForceLaw = ...)"
  annotation(Documentation(info = "Each law extends PartialForceLaw: from the gauge pressure, the contraction and its velocity it gives the force F before the muscle clamps it at zero, and the spring and damping coefficients K and B of the dynamic laws (zero for the static ones). The muscle hands every law its geometry record data; a law with coefficients of its own takes them from a record of Actuators.Data."));
end ForceLaws;
