within Pneumo.SampledIO;
block DeadBandHysteresis "Sampled valve command through hysteresis (play of width h) and a dead band (half width b) about the closed position u0"
  /* With v = u - u0 the spool follows a play operator of width h (static
     friction of the spool: it moves only once the command has moved by h
     since the last reversal), z_k = min(max(z_k-1, v - h/2), v + h/2), and
     its overlap hides the first b on each side: y = u0 + (z - b) for z > b,
     u0 + (z + b) for z < -b, u0 in between. h = b = 0: y = u. */
  extends Pneumo.SampledIO.PartialSampledBlock(y_start = u0);
  parameter Real u0 = 5 "Closed position of the command (the MPYE's 5 V)";
  parameter Real b(min = 0) = 0 "Half width of the dead band (V)";
  parameter Real h(min = 0) = 0 "Width of the hysteresis loop (V)";
  discrete Real z(start = 0) "Spool position after the play, as a command offset from u0";
equation
  when sample(t0, Ts) then
    z = min(max(pre(z), u - u0 - h/2), u - u0 + h/2);
    y = u0 + (if z > b then z - b elseif z < -b then z + b else 0);
  end when;
end DeadBandHysteresis;
