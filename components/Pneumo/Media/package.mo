within Pneumo;
package Media "Gas media: the interface PartialMedium, dry air (the default) and nitrogen"
  annotation(Documentation(info = "Every gas component declares replaceable package Medium = Pneumo.Media.Air constrainedby Pneumo.Media.PartialMedium and takes all gas properties from Medium; a model passes its medium down with redeclare package Medium = Medium."));
end Media;
