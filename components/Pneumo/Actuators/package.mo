within Pneumo;
package Actuators "Pneumatic actuators: the pneumatic artificial muscle"
  annotation(Documentation(info = "Muscle is a gas chamber whose volume follows its contraction, with a replaceable force law (ForceLaws). Data holds the parameter records that feed the muscle and its laws."));
end Actuators;
