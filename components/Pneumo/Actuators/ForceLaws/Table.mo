within Pneumo.Actuators.ForceLaws;
model Table "Static map F(P, eps) interpolated bilinearly in a CSV table"
  extends Pneumo.Actuators.ForceLaws.PartialForceLaw;
  parameter String fileName = "modelica://Pneumo/Actuators/DMSP20_200N_force.csv"
    "CSV map of the static force in N: rows gauge pressure in Pa, columns contraction (the shipped file is computed from the Tondu-Lopez fit: replace it with measured data)";
equation
  K = 0;
  B = 0;
  F = Pneumo.Functions.interpolateCsv2D(fileName, p_gauge, eps);
end Table;
