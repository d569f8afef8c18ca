within Pneumo.Actuators;
package Data "Parameter records of muscles and of their force models"
  annotation(Documentation(info = "Each record groups the parameters of one muscle or one force-model fit, with the source of every number. ThreeElementSeedSet32 is the seed paper's set (32), kept to reproduce the paper only: it is not physical."));
end Data;
