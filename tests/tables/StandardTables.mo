// Time tables declared as the Modelica Standard Library declares them (an external object
// whose C constructor and lookups pneumo implements natively), written here for the tests of
// tests/tables/test_standard_tables.cpp.
package StandardTables
  type Smoothness = enumeration(LinearSegments, ContinuousDerivative, ConstantSegments,
      MonotoneContinuousDerivative1, MonotoneContinuousDerivative2);
  type Extrapolation = enumeration(HoldLastPoint, LastTwoPoints, Periodic, NoExtrapolation);
  type TimeEvents = enumeration(Always, AtDiscontinuities, NoTimeEvents);

  class TimeTable
    extends ExternalObject;
    function constructor
      input String tableName;
      input String fileName;
      input Real table[:, :];
      input Real startTime;
      input Integer columns[:];
      input Smoothness smoothness;
      input Extrapolation extrapolation;
      input Real shiftTime = 0.0;
      input TimeEvents timeEvents = TimeEvents.Always;
      input Boolean verboseRead = true;
      output TimeTable externalCombiTimeTable;
    external "C" externalCombiTimeTable = ModelicaStandardTables_CombiTimeTable_init2(fileName,
        tableName, table, size(table, 1), size(table, 2), startTime, columns, size(columns, 1),
        smoothness, extrapolation, shiftTime, timeEvents, verboseRead);
    end constructor;
    function destructor
      input TimeTable externalCombiTimeTable;
    external "C" ModelicaStandardTables_CombiTimeTable_close(externalCombiTimeTable);
    end destructor;
  end TimeTable;

  function getValue
    input TimeTable tableID;
    input Integer icol;
    input Real timeIn;
    discrete input Real nextTimeEvent;
    discrete input Real pre_nextTimeEvent;
    output Real y;
  external "C" y = ModelicaStandardTables_CombiTimeTable_getValue(tableID, icol, timeIn,
      nextTimeEvent, pre_nextTimeEvent);
  end getValue;

  function getNextTimeEvent
    input TimeTable tableID;
    input Real timeIn;
    output Real nextTimeEvent;
  external "C" nextTimeEvent = ModelicaStandardTables_CombiTimeTable_nextTimeEvent(tableID, timeIn);
  end getNextTimeEvent;

  function getTmax
    input TimeTable tableID;
    output Real timeMax;
  external "C" timeMax = ModelicaStandardTables_CombiTimeTable_maximumTime(tableID);
  end getTmax;

  block Table "y = the table's columns at time, as Modelica.Blocks.Sources.CombiTimeTable"
    parameter Boolean tableOnFile = false;
    parameter String tableName = "NoName";
    parameter String fileName = "NoName";
    parameter Real table[:, :] = fill(0.0, 0, 2);
    parameter Integer columns[:] = 2:size(table, 2);
    parameter Smoothness smoothness = Smoothness.LinearSegments;
    parameter Extrapolation extrapolation = Extrapolation.LastTwoPoints;
    parameter Real startTime = 0;
    parameter Real shiftTime = startTime;
    final parameter Real t_max = getTmax(tableID);
    output Real y[size(columns, 1)];
  protected
    parameter TimeTable tableID = TimeTable(if tableOnFile then tableName else "NoName",
        if tableOnFile and fileName <> "NoName" then fileName else "NoName", table, startTime,
        columns, smoothness, extrapolation, shiftTime,
        if smoothness == Smoothness.LinearSegments then TimeEvents.Always
        elseif smoothness == Smoothness.ConstantSegments then TimeEvents.Always
        else TimeEvents.NoTimeEvents, false);
    discrete Real nextEvent(start = 0, fixed = true);
  equation
    when {time >= pre(nextEvent), initial()} then
      nextEvent = getNextTimeEvent(tableID, time);
    end when;
    for i in 1:size(columns, 1) loop
      y[i] = getValue(tableID, i, time, nextEvent, pre(nextEvent));
    end for;
  end Table;

  model Steps "constant, linear with a jump, periodic and Akima columns; their integrals"
    Table steps(table = [0, 1; 1, 3; 2, -2; 3, 5], smoothness = Smoothness.ConstantSegments,
                   extrapolation = Extrapolation.HoldLastPoint);
    Table linear(table = [0, 0, 0; 1, 2, 1; 1, 5, 1; 2, 7, 3], columns = {2, 3});
    Table periodic(table = [0, 0; 1, 1; 2, 0], extrapolation = Extrapolation.Periodic,
                   startTime = 0.5);
    Table akima(table = [0, 0; 1, 1; 2, 4; 3, 9; 4, 16; 5, 25],
                smoothness = Smoothness.ContinuousDerivative);
    Table akima2(table = [0, 0; 1, 1; 2, 0; 3, 1; 4, 0],
                 smoothness = Smoothness.ContinuousDerivative);
    Table file(tableOnFile = true, tableName = "tab1", fileName = "steps.txt");
    Real areaConstant(start = 0, fixed = true);
    Real areaLinear(start = 0, fixed = true);
    Real areaAkima(start = 0, fixed = true);
    Real fileEnd = file.t_max;
  equation
    der(areaConstant) = steps.y[1];
    der(areaLinear) = linear.y[1];
    der(areaAkima) = akima.y[1];
    annotation(experiment(StopTime = 6, Interval = 0.25, Tolerance = 1e-8));
  end Steps;

  model Outside "the time leaves a table without extrapolation"
    Table strict(table = [0, 0; 1, 1], extrapolation = Extrapolation.NoExtrapolation);
    annotation(experiment(StopTime = 2));
  end Outside;
end StandardTables;
