<?xml version="1.0" encoding="utf-8"?>
<!--
  A minimal OSP-IS system structure (libcosim's OspSystemStructure.xml): one DoubleTrack
  instance whose model options are given as initial values, which libcosim sets before
  initialization (they are Integer parameters of variability fixed):

    tire_model    = 2  HSRI (Dugoff)       (1 MagicFormula, the default)
    combined_slip = 1  None (pure slip)    (2 FrictionEllipse, 3 WeightingFunctions,
                                            4 TractionEllipse, the default)

  Usage: put DoubleTrack.fmu (`cargo xtask fmu` builds it into target/fmu/) beside this file;
  the source is resolved relative to this file's directory.  Then, e.g. with libcosimpy:

    from libcosimpy.CosimExecution import CosimExecution
    ex = CosimExecution.from_osp_config_file("examples/osp/OspSystemStructure.xml")
    ex.simulate_until(3 * 10**9)   # nanoseconds: 3 s in 10 ms steps (BaseStepSize)

  or with libcosim's command-line tool: `cosim run <this directory>` (`cosim help run` lists
  its options, e.g. for the end time and the output directory).  Nothing steers the car in
  this file: add a manipulator, a scenario or connections for delta_fl, delta_fr, ...

  tests/test_importers.py loads this file (beside a link to the FMU) with libcosim, runs its
  step-steer maneuver and checks that the options arrive: the results equal fmpy's with the
  same options and differ from those with the defaults.
-->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.01</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="car" source="DoubleTrack.fmu" stepSize="0.01">
      <InitialValues>
        <InitialValue variable="tire_model">
          <Integer value="2"/>
        </InitialValue>
        <InitialValue variable="combined_slip">
          <Integer value="1"/>
        </InitialValue>
      </InitialValues>
    </Simulator>
  </Simulators>
</OspSystemStructure>
